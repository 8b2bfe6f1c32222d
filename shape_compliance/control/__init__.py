"""The control law: shape controllers and CPGs, their dynamics, forcing, limits and tuning.

``interface`` is what a controller is to its callers; ``controller`` and ``cpg`` are the two
kinds; ``dynamics`` (eqs. 9-10, the one integrator), ``forcing`` (the terms of F_sigma),
``limits``, ``adaptation`` and ``tuning`` are their parts; ``families`` names the shape
function a configuration describes and ``factory`` builds a controller from a plain dict.
No ROS here.
"""
