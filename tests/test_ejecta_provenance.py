"""analysis/ejecta_provenance.py by hand: the crossed particles' initial positions per speed band, 3-D and RZ."""
import numpy as np
import pytest
import xarray as xr

from .helpers import load_analysis


def _module():
    return load_analysis("ejecta_provenance")


def _folder(tmp_path, geometry):
    """Three particles: 0 and 2 cross (at 200 m/s and at 5 m/s), 1 does not; M U = 1000 kg m/s."""
    (tmp_path / "snapshots").mkdir()
    r0, z0 = np.array([1.0, 2.0, 3.0]), np.array([-0.5, -1.0, -2.0])
    if geometry == "rz":
        snap = xr.Dataset(coords={"r": ("particle", r0), "z": ("particle", z0)})
        cross = dict(r=("crossing", [2.0, 4.0]), v_r=("crossing", [120.0, 3.0]))
    else:  # the 3-D particles lie along y, the crossings along x: the radial parts are what counts
        snap = xr.Dataset(coords={"x": ("particle", np.zeros(3)), "y": ("particle", r0), "z": ("particle", z0)})
        cross = dict(x=("crossing", [2.0, 4.0]), y=("crossing", [0.0, 0.0]), v_x=("crossing", [120.0, 3.0]),
                     v_y=("crossing", [0.0, 0.0]))
    snap.to_netcdf(tmp_path / "snapshots" / "snap_0000.nc")
    xr.Dataset(attrs={"projectile_mass": 1.0, "impact_speed": 1000.0}).to_netcdf(tmp_path / "summary.nc")
    xr.Dataset(dict(particle=("crossing", [0, 2]), mass=("crossing", [1.0, 10.0]), v_z=("crossing", [160.0, 4.0]),
                    speed=("crossing", [200.0, 5.0]), time=("crossing", [0.01, 0.5]),
                    is_ejecta=("crossing", np.array([1, 1], np.int8)), **cross)).to_netcdf(tmp_path / "ejecta.nc")
    return tmp_path


@pytest.mark.parametrize("geometry", ["3d", "rz"])
def test_provenance_by_hand(tmp_path, geometry):
    rows = _module().provenance(_folder(tmp_path, geometry), height=0.8)
    fast, slow = rows[0], rows[3]  # > 100 m/s and 3-10 m/s
    assert fast["band"] == (100.0, np.inf) and slow["band"] == (3.0, 10.0)
    assert fast["mass"] == 1.0 and fast["beta_minus_one"] == pytest.approx(0.16)  # 1 kg x 160 m/s / 1000
    assert slow["mass"] == 10.0 and slow["beta_minus_one"] == pytest.approx(0.04)
    assert fast["r0"][0] == pytest.approx(1.0) and fast["depth0"][0] == pytest.approx(0.5)
    assert slow["r0"][0] == pytest.approx(3.0) and slow["depth0"][0] == pytest.approx(2.0)
    # launch radius: the crossing radius 0.8 m back along the velocity, r - 0.8 v_r / v_z
    assert fast["launch_r"] == pytest.approx(2.0 - 0.8 * 120.0 / 160.0)
    assert slow["launch_r"] == pytest.approx(4.0 - 0.8 * 3.0 / 4.0)
    assert fast["slope"] == pytest.approx(0.75) and slow["time"] == pytest.approx(0.5)
    assert rows[1]["mass"] == 0.0 and np.isnan(rows[1]["r0"][0])  # an empty band
