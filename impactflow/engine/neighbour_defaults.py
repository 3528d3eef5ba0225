"""The Verlet skin's default (engine.neighbours.VerletReference), importable without numba (the scene schema)."""

#: the skin as a fraction of h: the neighbour lists reach SUPPORT (1 + skin) h and are reused until a particle
#: has moved half of it (docs/performance.md gives the measured choice)
DEFAULT_NEIGHBOUR_SKIN = 0.1
