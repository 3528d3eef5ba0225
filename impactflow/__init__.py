"""impactflow: SPH impacts into porous brittle solids, and the campaigns around them."""
import hashlib
import os
from pathlib import Path

__version__ = "0.1.0"


def _source_digest():
    """Hash of every module of the package: the key of the numba disk cache."""
    h = hashlib.sha1(__version__.encode())
    for path in sorted(Path(__file__).parent.rglob("*.py")):
        h.update(str(path.relative_to(Path(__file__).parent)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def _configure_numba_cache():
    """Compiled kernels are cached (``cache=True``) in a folder keyed by the source digest.

    numba invalidates a cached function only when its own file changes, not
    when a jitted function it calls from another module does; keying the
    whole cache by the package's sources makes any edit or upgrade recompile
    everything once, and keeps the cache out of (possibly read-only)
    site-packages.  NUMBA_CACHE_DIR, when set, is left alone.
    """
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "impactflow" / "numba"
    target = base / _source_digest()
    try:
        target.mkdir(parents=True, exist_ok=True)
    except OSError:
        return  # numba falls back to __pycache__ next to the sources
    # through the environment, so that importing impactflow does not import numba: numba reads
    # NUMBA_NUM_THREADS once, at its import, and a dask worker sets it only after start-up
    os.environ["NUMBA_CACHE_DIR"] = str(target)
    import sys
    if "numba" in sys.modules:
        sys.modules["numba"].config.CACHE_DIR = str(target)


_configure_numba_cache()
