"""The paper's figures, one module each (fig2 ... fig9; Fig. 10's protocol is a package).

Each is a figure module (:mod:`shape_compliance.experiments.figure`: ``specs``, ``report``,
``run``); ``experiment <name>`` imports it by name.
"""
