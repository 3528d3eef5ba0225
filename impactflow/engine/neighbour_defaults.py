"""The Verlet skin's default (engine.neighbours.VerletReference), importable without numba (the scene schema)."""

#: the least skin as a fraction of h: the neighbour lists reach at least SUPPORT (1 + skin) h (a fast particle's
#: skin is wider: engine.neighbours.speed_skin) and are reused until a particle has moved half of its own
#: (docs/performance.md gives the measured choice)
DEFAULT_NEIGHBOUR_SKIN = 0.1
