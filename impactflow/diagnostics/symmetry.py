"""The whole body from the particles a run simulates (SI).

A 3-D half domain (``run.symmetry = 'mirror_y'``, engine.axis) simulates the particles with y > 0; each
stands for itself and its mirror image across the impact plane y = 0, which has the same mass, x and z
and the opposite y and v_y.  `WholeBody` is the one place that turns the half's figures into the whole
body's: masses (and energies) times 2, x and z momenta times 2, the y momentum of a pair zero, and, for
the geometric diagnostics (the crater), the particles together with their images.  In RZ each particle
is a ring whose net radial momentum is zero (factor 1, axis 0 cancels); without symmetry it changes
nothing.
"""
import numpy as np


class WholeBody:
    """symmetry: 'none' or 'mirror_y'; geometry: 'cartesian' or 'rz'.

    ``factor``: how many bodies' worth of mass each particle's mass stands for (2 for mirror_y, else 1);
    ``cancelled``: the momentum components that cancel between a particle and its images."""

    def __init__(self, symmetry="none", geometry="cartesian"):
        self.mirror_y = symmetry == "mirror_y"
        self.factor = 2.0 if self.mirror_y else 1.0
        self.cancelled = (0,) if geometry == "rz" else ((1,) if self.mirror_y else ())

    def mass(self, m):
        """The whole-body mass (kg) (or energy, J) of particle masses (energies) m."""
        return self.factor * np.asarray(m, float)

    def cancel(self, p):
        """Momentum p (kg m/s, (d,)) of whole-body masses with the components that cancel set to 0."""
        p = np.array(p, dtype=float)
        for a in self.cancelled:
            p[a] = 0.0
        return p

    def totals(self, totals):
        """(mass kg, momentum kg m/s, energy J) of the particles -> of the whole body."""
        m, mom, e = totals
        return float(self.factor * m), self.cancel(self.factor * np.asarray(mom, float)), float(self.factor * e)

    def images(self, x, v, *per_particle):
        """(x, v, *per_particle) of the particles and, for mirror_y, their mirror images appended (y -> -y,
        v_y -> -v_y, the other arrays repeated; None stays None)."""
        if not self.mirror_y:
            return (x, v) + per_particle
        xm, vm = np.array(x, float), np.array(v, float)
        xm[:, 1] *= -1.0
        vm[:, 1] *= -1.0
        rest = tuple(None if a is None else np.concatenate([np.asarray(a), np.asarray(a)]) for a in per_particle)
        return (np.concatenate([x, xm]), np.concatenate([v, vm])) + rest

    def describe(self):
        """The summary.nc / ejecta.nc attributes that say what the figures stand for."""
        if not self.mirror_y:
            return {}
        return dict(symmetry="mirror_y",
                    symmetry_description="half domain y >= 0 mirrored in the plane y = 0 (the SPH sums saw the "
                                         "mirror images); reported values are whole-body: masses, energies and the "
                                         "x and z momenta of the half doubled, the y momentum of a particle and its "
                                         "image zero; ejecta.nc's mass is the mass of the particle and its image")
