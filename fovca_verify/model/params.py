"""Model parameters of the paper (Sec. II–IV), with the Sec. VI values as defaults.

Two kinds of rule apply to a parameter set:

* **physical rules** — a value that makes the model meaningless (NaN, a non-positive radius or
  time step, ``v_minus > v_plus``, ``R_s <= R_a`` ...). :class:`Params` refuses it with a
  :class:`ParamError` naming the field, the value and the rule.
* **the paper's hypotheses** — conditions that the proofs of Propositions 1 and 2 need
  (``alpha_s > pi/2``, ``0 < rho < alpha_s - pi/2`` ...). Breaking them is allowed, because
  exploring beyond them is part of the job; :meth:`Params.hypotheses_violated` lists which ones
  a parameter set breaks.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

from ..errors import InputError, Ref

__all__ = [
    "HALF_PI",
    "PaperHypothesis",
    "ParamError",
    "Params",
    "field_names",
    "number_of",
    "params_with",
    "parse_assignment",
    "rho_boundary",
    "split_assignment",
]

HALF_PI = math.pi / 2


def rho_boundary(alpha_s: float) -> tuple[float, float] | None:
    r"""``(low, high)``: Prop. 1 fails exactly for ``high < rho < low`` (radians).

    .. math::

        a = \alpha_s - \frac{\pi}{2}, \qquad
        \rho^* = a - \arcsin(\tan a), \qquad
        \rho_{high} = a - \pi + \arcsin(\tan a)

    With ``a = alpha_s - pi/2``: ``low = rho* = a - asin(tan a)``, ``high = a - pi + asin(tan
    a)``, the roots of ``l_sat = v tan a`` (eq. 12 against the blind set's closing rate);
    ``None`` when ``tan a >= 1`` (``alpha_s >= 135 deg``: every ``rho`` works) or ``a <= 0``.
    The one place this boundary is computed (``fovca prove``'s P1-boundary, the envelope overlay).

    Parameters
    ----------
    alpha_s : float
        The field-of-view half-angle (radians).

    Examples
    --------
    >>> [round(math.degrees(x), 3) for x in rho_boundary(math.radians(110.0))]
    [-1.344, -138.656]
    >>> rho_boundary(math.radians(140.0)) is None
    True
    """
    a = alpha_s - HALF_PI
    if a <= 0 or math.tan(a) >= 1.0:
        return None
    root = math.asin(math.tan(a))
    return a - root, a - math.pi + root


class ParamError(InputError):
    """A parameter value breaks a physical rule; the message names field, value and rule."""


@dataclass(frozen=True, slots=True)
class PaperHypothesis:
    """One hypothesis of the paper that a parameter set breaks."""

    name: str
    equations: str
    rule: str
    consequence: str

    def __str__(self) -> str:
        return f"{self.rule} ({self.equations}): {self.consequence}"


def _is_real(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


@dataclass(frozen=True, kw_only=True, slots=True)
class Params:
    """Parameters of the model; defaults are the values of Sec. VI of the paper.

    Angles are in radians. ``k_yaw`` is the coefficient ``k`` of the yaw-avoidance term
    ``-k pi v_max / d_ij``: eq. (15) prints ``k = 2``; eq. (21) and the earlier work [12] use
    ``k = 1`` (the paper's footnote calls that half of what the proof needs).

    :attr:`FIELDS` is the documented order of the fields as a float64 vector ``p``: the
    kernel's parameter matrix (:func:`fovca_verify.engines.kernel.param_matrix`) and the ``p`` of a
    compiled controller (:mod:`fovca_verify.engines.compiled`) hold ``p[k] = getattr(params,
    FIELDS[k])``.

    Examples
    --------
    >>> p = Params()
    >>> round(math.degrees(p.alpha_s), 6), p.R_a, p.R_s, p.K_avoid
    (110.0, 4.0, 20.0, 80.0)
    >>> Params(alpha_s=1.5).hypotheses_violated()[0].name
    'fov-wider-than-hemisphere'
    """

    FIELDS: ClassVar[tuple[str, ...]] = (
        "v_plus", "v_minus", "alpha_s", "r", "R_a", "R_s", "K_a", "K_z", "K_nav", "K_avoid",
        "rho", "dt", "k_yaw",
    )  # fmt: skip
    """The fields in vector order (the declaration order; a test holds them equal)."""

    v_plus: float = 0.5
    v_minus: float = 0.4
    alpha_s: float = math.radians(110.0)
    r: float = 1.0
    R_a: float = 4.0
    R_s: float = 20.0
    K_a: float = 1.0
    K_z: float = 1.0
    K_nav: float = 0.2
    K_avoid: float = 80.0
    rho: float = math.radians(5.0)
    dt: float = 0.05
    k_yaw: float = 2.0

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if not _is_real(value):
                raise ParamError(
                    f"parameter {field.name}={value!r}: must be a real number "
                    f"(got {type(value).__name__})"
                )
            if not math.isfinite(value):
                raise ParamError(f"parameter {field.name}={value!r}: must be finite")
            object.__setattr__(self, field.name, float(value))
        for name, ok, rule in self._physical_rules():
            if not ok:
                raise ParamError(f"parameter {name}={getattr(self, name)!r}: {rule}")

    def _physical_rules(self) -> list[tuple[str, bool, str]]:
        return [
            ("v_plus", self.v_plus > 0, "must be > 0 (maximum horizontal speed, eq. 2)"),
            ("v_minus", self.v_minus > 0, "must be > 0 (eq. 2: 0 < v_minus)"),
            (
                "v_minus",
                self.v_minus <= self.v_plus,
                f"must be <= v_plus={self.v_plus!r} (eq. 2: v_minus <= v_plus)",
            ),
            ("alpha_s", 0 < self.alpha_s <= math.pi, "must be in (0, pi] (FOV half-angle)"),
            ("r", self.r > 0, "must be > 0 (collision-sphere radius)"),
            ("R_a", self.R_a >= 0, "must be >= 0 (avoid-only distance, eq. 7)"),
            (
                "R_s",
                self.R_s > self.R_a,
                f"must be > R_a={self.R_a!r} (eq. 7 divides by R_s - R_a)",
            ),
            ("K_a", self.K_a >= 0, "must be >= 0 (heading gain, eq. 15)"),
            ("K_z", self.K_z >= 0, "must be >= 0 (vertical gain, eq. 14)"),
            ("K_nav", self.K_nav >= 0, "must be >= 0 (navigation gain, eq. 4)"),
            ("K_avoid", self.K_avoid >= 0, "must be >= 0 (avoidance gain, eq. 5)"),
            ("rho", abs(self.rho) < math.pi, "must be in (-pi, pi) (margin angle, eq. 12)"),
            ("dt", self.dt > 0, "must be > 0 (time step)"),
            ("k_yaw", self.k_yaw >= 0, "must be >= 0 (yaw-avoidance coefficient, eq. 15)"),
        ]

    # -- derived quantities ---------------------------------------------------------------

    @property
    def dv(self) -> float:
        r"""Speed range ``Delta v = v_plus - v_minus`` (eq. 2).

        .. math::

            \Delta v = v_+ - v_-, \qquad 0 < v_- \le v_i \le v_+

        Examples
        --------
        >>> round(Params().dv, 12)
        0.1
        """
        return self.v_plus - self.v_minus

    @property
    def climb_sine(self) -> float:
        r"""``max(sin(alpha_s - pi/2 - rho), 0)``, the factor of eqs. (12)–(13).

        .. math::

            s = \max\left(\sin\left(\alpha_s - \frac{\pi}{2} - \rho\right), 0\right)

        The paper assumes ``0 < rho < alpha_s - pi/2`` so the sine is positive. Beyond that
        hypothesis the printed value is ``<= 0``; a speed bound cannot be negative, so the
        model then holds height (bound 0). Literally, eq. (14) with a negative ``l_sat`` would
        command ``l = l_sat`` at every step.

        Examples
        --------
        >>> round(Params().climb_sine, 6), Params(rho=0.5).climb_sine
        (0.258819, 0.0)
        """
        return max(math.sin(self.alpha_s - HALF_PI - self.rho), 0.0)

    @property
    def l_max(self) -> float:
        r"""Maximum vertical speed ``l_max = v_plus sin(alpha_s - pi/2 - rho)`` (eq. 13).

        .. math::

            l_{max} = v_+ \sin\left(\alpha_s - \frac{\pi}{2} - \rho\right)

        Examples
        --------
        >>> round(Params().l_max, 6)
        0.12941
        """
        return self.v_plus * self.climb_sine

    @property
    def v_max(self) -> float:
        r"""Absolute maximum speed ``v_max = sqrt(v_plus^2 + l_max^2)`` (Sec. IV-B).

        .. math::

            v_{max} = \sqrt{v_+^2 + l_{max}^2}

        Examples
        --------
        >>> round(Params().v_max, 6)
        0.516475
        """
        return math.hypot(self.v_plus, self.l_max)

    def l_sat(self, v: float) -> float:
        r"""Vertical-speed saturation ``l_sat = v sin(alpha_s - pi/2 - rho)`` (eq. 12).

        .. math::

            l_{sat} = v_i \sin\left(\alpha_s - \frac{\pi}{2} - \rho\right)

        Eq. (12) also states ``0 < l_sat < v_i sin(alpha_s - pi/2)``, i.e. the hypothesis
        ``0 < rho < alpha_s - pi/2`` (see :meth:`hypotheses_violated`); outside it the sine is
        clipped at 0 (:attr:`climb_sine`).

        Examples
        --------
        >>> round(Params().l_sat(0.4), 6)
        0.103528
        """
        return v * self.climb_sine

    # -- the paper's hypotheses -----------------------------------------------------------

    def hypotheses_violated(self) -> list[PaperHypothesis]:
        """The hypotheses of the paper that these values break (empty: all hold)."""
        wide = self.alpha_s - HALF_PI
        checks = [
            PaperHypothesis(
                "fov-wider-than-hemisphere",
                "Sec. II, Prop. 1",
                f"alpha_s > pi/2 (alpha_s={self.alpha_s!r})",
                "the blind cone of eq. 8 no longer lies behind the aircraft",
            )
            if wide <= 0
            else None,
            PaperHypothesis(
                "margin-angle-positive",
                "eqs. 12-13",
                f"rho > 0 (rho={self.rho!r})",
                "l_sat reaches v sin(alpha_s - pi/2); eq. 19's chain fails, though Prop. 1 "
                "itself holds down to rho* (see fovca prove, P1-boundary)",
            )
            if self.rho <= 0
            else None,
            PaperHypothesis(
                "margin-angle-below-fov",
                "eqs. 12-13",
                f"rho < alpha_s - pi/2 (rho={self.rho!r}, alpha_s - pi/2={wide!r})",
                "l_sat <= 0: the model holds height",
            )
            if self.rho >= wide
            else None,
            PaperHypothesis(
                "vertical-gain-positive",
                "eq. 14",
                f"K_z > 0 (K_z={self.K_z!r})",
                "no vertical avoidance",
            )
            if self.K_z <= 0
            else None,
            PaperHypothesis(
                "yaw-coefficient-2pi",
                "eq. 15, eqs. 22-23",
                f"k_yaw >= 2 (k_yaw={self.k_yaw!r})",
                "the turn in eq. 23 integrates to less than pi",
            )
            if self.k_yaw < 2
            else None,
        ]
        return [h for h in checks if h is not None]

    # -- construction helpers -------------------------------------------------------------

    def replace(self, **changes: Any) -> Params:
        """A copy with some fields changed (validated like the constructor)."""
        unknown = sorted(set(changes) - set(field_names()))
        if unknown:
            raise ParamError(
                f"unknown parameter {unknown[0]!r}: known are {', '.join(field_names())}"
            )
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, float]:
        """All fields as a plain dict (JSON-ready, angles in radians)."""
        return {name: getattr(self, name) for name in field_names()}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Params:
        """Params from a mapping of field names (unknown names are an error)."""
        return cls().replace(**dict(data))


def field_names() -> tuple[str, ...]:
    """Names of the :class:`Params` fields, in declaration order."""
    return tuple(f.name for f in dataclasses.fields(Params))


def split_assignment(
    text: str, argument: str, known: Sequence[str], noun: str, example: str,
    error: type[InputError] = ParamError,
) -> tuple[str, str]:  # fmt: skip
    """``NAME=VALUE`` split into its name, one of ``known`` (a ``noun``), and its raw value;
    else one ``error`` naming ``argument``, with ``example`` of the form."""
    name, sep, raw = text.partition("=")
    name, raw = name.strip(), raw.strip()
    if not sep or not name:
        raise error(Ref(argument), f" {text!r}: expected NAME=VALUE, e.g. {example}")
    if name not in known:
        listed = ", ".join(known)
        raise error(Ref(argument), f" {text!r}: unknown {noun} {name!r}; known are {listed}")
    return name, raw


def number_of(
    raw: str, text: str, argument: str, error: type[InputError] = ParamError
) -> float:  # fmt: skip
    """``raw`` as a float, a ``deg`` suffix converting degrees to radians (``110deg``); else
    one ``error`` naming ``argument`` and the assignment ``text``."""
    scale = 1.0
    if raw.endswith("deg"):
        raw, scale = raw[:-3], math.pi / 180.0
    try:
        return float(raw) * scale
    except ValueError:
        raise error(Ref(argument), f" {text!r}: {raw!r} is not a number") from None


def parse_assignment(text: str, argument: str = "param") -> tuple[str, float]:
    """Parse ``NAME=VALUE`` (as given to ``--param``) into a validated pair.

    ``VALUE`` is a float; a ``deg`` suffix converts degrees to radians (``alpha_s=110deg``).
    A :class:`ParamError` names ``argument``, the argument ``text`` came from.
    """
    name, raw = split_assignment(text, argument, field_names(), "parameter", "alpha_s=1.9")
    return name, number_of(raw, text, argument)


def params_with(base: Params, assignments: list[str]) -> Params:
    """``base`` with ``--param NAME=VALUE`` assignments applied and validated."""
    changes = dict(parse_assignment(a) for a in assignments)
    return base.replace(**changes) if changes else base
