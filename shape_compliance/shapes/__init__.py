"""Shape functions: theta = h(sigma), their Jacobians and shape bases."""

from shape_compliance.shapes.base import body_arc_length, ShapeFunction
from shape_compliance.shapes.hexapod import gravity_feedforward_from_stance, HexapodLegs
from shape_compliance.shapes.learned import fit_learned_basis, LearnedBasis, load_learned_basis
from shape_compliance.shapes.serpenoid import Serpenoid
from shape_compliance.shapes.windows import ActivationWindows, TorsionalWindows, window_layout

__all__ = ['body_arc_length', 'ShapeFunction', 'Serpenoid', 'ActivationWindows',
           'TorsionalWindows', 'window_layout', 'HexapodLegs', 'gravity_feedforward_from_stance',
           'LearnedBasis', 'fit_learned_basis', 'load_learned_basis']
