"""Registry of verification problems and their parameters.

A problem is a function ``run(params) -> VerificationResult`` registered with
its defaults (pyro2/PyClaw style: every problem builds from its defaults
alone, so tests can run each at tiny size). ``--set key=value`` may change
any default; unknown keys are rejected with the allowed ones.
"""
import difflib
from dataclasses import dataclass, field
from typing import Callable

PROBLEMS = {}


class VerificationError(ValueError):
    """Bad problem name or parameter (a one-line message for the CLI)."""


@dataclass
class Problem:
    name: str
    description: str
    defaults: dict
    run: Callable
    resolution_key: str = "resolution"


@dataclass
class VerificationResult:
    """Final particles as a Dataset (with the error norms as attributes) and a summary line."""
    dataset: object
    errors: dict
    summary: str
    extra: dict = field(default_factory=dict)


def register(name, description, defaults):
    def deco(fn):
        if "resolution" not in defaults:
            raise ValueError(f"problem {name} has no 'resolution' default")
        PROBLEMS[name] = Problem(name, description, dict(defaults), fn)
        return fn
    return deco


def get_problem(name):
    if name not in PROBLEMS:
        allowed = ", ".join(sorted(PROBLEMS))
        hint = difflib.get_close_matches(name, PROBLEMS, n=1)
        dym = f" (did you mean '{hint[0]}'?)" if hint else ""
        raise VerificationError(f"unknown verification problem '{name}'{dym}; allowed: {allowed}")
    return PROBLEMS[name]


def _convert(problem, key, text, default):
    try:
        if default is None:  # a switch whose default depends on the set-up: on, off or auto
            low = str(text).lower()
            if low in ("auto", "none"):
                return None
            return _convert(problem, key, text, False)
        if isinstance(default, bool):
            low = str(text).lower()
            if low in ("1", "true", "yes", "on"):
                return True
            if low in ("0", "false", "no", "off"):
                return False
            raise ValueError
        if isinstance(default, int):
            return int(text)
        if isinstance(default, float):
            return float(text)
        return str(text)
    except ValueError:
        kind = "on, off or auto" if default is None else f"a {type(default).__name__}"
        raise VerificationError(f"problem '{problem.name}': --set {key}={text}: expected {kind}") from None


def resolve_params(problem, overrides=(), resolution=None):
    """Defaults updated by 'key=value' strings (or a dict) and an explicit resolution."""
    params = dict(problem.defaults)
    items = overrides.items() if isinstance(overrides, dict) else []
    if not isinstance(overrides, dict):
        parsed = []
        for item in overrides:
            if "=" not in item:
                raise VerificationError(f"--set {item!r}: expected key=value")
            k, v = item.split("=", 1)
            parsed.append((k.strip(), v.strip()))
        items = parsed
    for key, value in items:
        if key not in params:
            allowed = ", ".join(sorted(params))
            hint = difflib.get_close_matches(key, params, n=1)
            dym = f" (did you mean '{hint[0]}'?)" if hint else ""
            raise VerificationError(
                f"problem '{problem.name}': unknown --set key '{key}'{dym}; allowed: {allowed}")
        params[key] = _convert(problem, key, value, problem.defaults[key]) if isinstance(value, str) else value
    if resolution is not None:
        params["resolution"] = resolution
    if params["resolution"] <= 0:
        raise VerificationError(
            f"problem '{problem.name}': resolution must be a positive integer (got {params['resolution']})")
    return params


def run_problem(name, overrides=(), resolution=None):
    problem = get_problem(name)
    params = resolve_params(problem, overrides, resolution)
    return problem.run(params)
