"""Experiments of the paper run through the real nodes: launching, analysis and plots."""
