"""Shape functions: theta = h(sigma), their Jacobians and shape bases."""

from shape_compliance.shapes.base import body_arc_length, ShapeFunction
from shape_compliance.shapes.serpenoid import Serpenoid

__all__ = ['body_arc_length', 'ShapeFunction', 'Serpenoid']
