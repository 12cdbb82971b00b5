"""appfab: computational appearance fabrication from Python (docs/python.md).

The SDK's C++ library through pybind11 (appfab._appfab): measurements, databases, recipes and
pigment sets; the forward models on numpy arrays (qd_profile, rho, albedo_from_rho, run_mc);
fit_material, fit_pigments, recipe, dilution_plan; colour (Colorimeter, ciede2000, ...);
lens.design and cam.plan. Every library failure is raised as appfab.Error carrying appfab's message.
"""
from ._appfab import *  # noqa: F401,F403
from ._appfab import Error, __version__, cam, lens  # noqa: F401
