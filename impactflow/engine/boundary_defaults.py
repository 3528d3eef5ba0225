"""Defaults of the absorbing boundary layer (engine.boundary explains them), kept free of numba
so that the scene schema can import them without loading the kernels (campaign workers set
their thread count before numba is imported)."""

#: layer thickness in local particle spacings (at the boundary)
DEFAULT_LAYERS = 2.0
#: sigma_max L / c_l
DEFAULT_STRENGTH = 3.25
