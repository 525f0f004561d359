# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Time-step policies: named objects that install themselves on the current YADE scene.

A policy is what a user chooses to set O.dt: a time stepper engine (DepthTimeStepper, YADE's
GlobalStiffnessTimeStepper) or a fixed step (a fraction of utils.RayleighWaveTimeStep, of
utils.PWaveTimeStep, or of a given reference step). Names, as parse() reads them:

    depth            DepthTimeStepper at its default safety     depth:S   ... at safety S (e.g. depth:0.8)
    depthtol:T       DepthTimeStepper(collisionTolerance=T), default safety: each collision's realised
                     restitution within the relative error T (e.g. depthtol:0.01)
    gsts             GlobalStiffnessTimeStepper, default safety  gsts:S    ... at timestepSafetyCoefficient S
    rayleigh:F       F x utils.RayleighWaveTimeStep()            pwave:F   F x utils.PWaveTimeStep()
    fixed:F          F x a reference step passed to install() (e.g. the measured stability limit)
    ...@K            a stepper updated every K steps (timeStepUpdateInterval=K): depth@1, depth@10,
                     depth:0.95@100, gsts@10, depthtol:0.01@10 (for the stability matrix)

Steppers run at their engine's default interval (DepthTimeStepper: automatic, 0; GSTS: every step) unless @K is
given, and are placed by scenes.add_stepper.
install() returns the policy's step just after installation (for a stepper: the step it takes at its
first update, which needs a step of the scene: it is taken by the caller's run, so install() returns NaN).

Used by the benchmark suite, the stability matrix and the accuracy study: policy.install(reference_dt=...) on a built scene, then run.
"""
import math

from . import validate


class Policy:
    """Base class: a named way of setting O.dt. Subclasses define install()."""

    kind = ""
    needs_reference = False

    def __init__(self, value=None):
        self.value = value

    @property
    def name(self):
        """The string parse() reads back."""
        return self.kind if self.value is None else f"{self.kind}:{self.value:g}"

    @property
    def is_stepper(self):
        """True if an engine sets the step during the run (the step may change)."""
        return False

    def install(self, reference_dt=None):
        """Install on the current scene (yade.O); returns the fixed step set, or NaN for a stepper."""
        raise NotImplementedError

    def __repr__(self):
        return f"policy({self.name!r})"

    def __eq__(self, other):
        return isinstance(other, Policy) and other.name == self.name

    def __hash__(self):
        return hash(self.name)


class _Stepper(Policy):
    default_interval = 1  # the engine's own default timeStepUpdateInterval (no @K in the name)

    def __init__(self, value=None, interval=None):
        interval = self.default_interval if interval is None else interval
        interval = int(validate.positive("interval", interval)) if interval != 0 else 0
        super().__init__(value)
        self.interval = interval

    @property
    def name(self):
        base = Policy.name.fget(self)
        return base if self.interval == self.default_interval else f"{base}@{self.interval}"

    @property
    def is_stepper(self):
        return True

    def make(self):
        raise NotImplementedError

    def install(self, reference_dt=None):
        from .scenes import add_stepper
        self.engine = add_stepper(self.make())
        return math.nan

    def stepper(self):
        """The installed engine (after install())."""
        return self.engine


class Depth(_Stepper):
    """DepthTimeStepper (this project) as a user writes it (its automatic interval; @K: every K steps); value =
    safety (None: its default)."""
    kind = "depth"
    default_interval = 0

    def __init__(self, value=None, interval=None):
        if value is not None:
            validate.in_range("safety", value, 0.0, 1.0, hi_open=False)
        super().__init__(value, interval)

    def make(self):
        from yade.wrapper import DepthTimeStepper
        ts = DepthTimeStepper(timeStepUpdateInterval=self.interval)
        if self.value is not None:
            ts.safety = self.value
        return ts


class DepthTol(_Stepper):
    """DepthTimeStepper with collisionTolerance = value (at its default safety and automatic interval): the step
    also keeps the realised restitution of every binary collision within that relative error."""
    kind = "depthtol"
    default_interval = 0

    def __init__(self, value, interval=None):
        validate.in_range("collisionTolerance", value, 0.0, 1.0)
        super().__init__(float(value), interval)

    def make(self):
        from yade.wrapper import DepthTimeStepper
        return DepthTimeStepper(timeStepUpdateInterval=self.interval, collisionTolerance=self.value)


class Gsts(_Stepper):
    """YADE's GlobalStiffnessTimeStepper, updated at every step; value = timestepSafetyCoefficient
    (None: its default, 0.8). defaultDt = utils.PWaveTimeStep() (before contacts), maxDt =
    utils.RayleighWaveTimeStep(): uncapped, GSTS reads the near-zero stiffness of just-touching Hertz
    contacts and takes a huge step (0.06 s, 8000 P-wave steps, at the second step of a 1-D column of 100
    spheres), which throws the column apart. cap=False leaves maxDt at GSTS's default (for its own step on
    a scene at rest)."""
    kind = "gsts"

    def __init__(self, value=None, interval=1, cap=True):
        if value is not None:
            validate.in_range("safety", value, 0.0, 1.0, hi_open=False)
        super().__init__(value, interval)
        self.cap = cap

    def make(self):
        from yade import utils
        from yade.wrapper import GlobalStiffnessTimeStepper
        ts = GlobalStiffnessTimeStepper(timeStepUpdateInterval=self.interval, defaultDt=utils.PWaveTimeStep())
        if self.cap:
            ts.maxDt = utils.RayleighWaveTimeStep()
        if self.value is not None:
            ts.timestepSafetyCoefficient = self.value
        return ts


class _Fixed(Policy):
    def __init__(self, value):
        validate.positive("factor", value)
        super().__init__(float(value))

    def base_dt(self, reference_dt):
        raise NotImplementedError

    def install(self, reference_dt=None):
        from yade import O
        dt = self.value * self.base_dt(reference_dt)
        validate.positive(f"{self.name}: dt", dt)
        O.dynDt = False
        O.dt = dt
        return dt


class Rayleigh(_Fixed):
    """O.dt = F x utils.RayleighWaveTimeStep() of the scene, fixed."""
    kind = "rayleigh"

    def base_dt(self, reference_dt):
        from yade import utils
        return utils.RayleighWaveTimeStep()


class PWave(_Fixed):
    """O.dt = F x utils.PWaveTimeStep() of the scene, fixed."""
    kind = "pwave"

    def base_dt(self, reference_dt):
        from yade import utils
        return utils.PWaveTimeStep()


class Fixed(_Fixed):
    """O.dt = F x reference_dt (given to install(), e.g. a measured stability limit), fixed."""
    kind = "fixed"
    needs_reference = True

    def base_dt(self, reference_dt):
        if reference_dt is None:
            raise ValueError(f"{self.name}: reference_dt is needed (fixed:F is F x a given step)")
        return validate.positive("reference_dt", reference_dt)


KINDS = {c.kind: c for c in (Depth, DepthTol, Gsts, Rayleigh, PWave, Fixed)}


def parse(name):
    """Policy from its name ('depth', 'depth:0.8', 'gsts:0.5', 'rayleigh:0.2', 'pwave:0.3', 'fixed:0.9',
    'depth@10', 'depth:0.95@100', 'depthtol:0.01'); ValueError naming the policy for an unknown kind or a missing/bad value."""
    if isinstance(name, Policy):
        return name
    spec, at, interval = str(name).strip().partition("@")
    kind, sep, value = spec.partition(":")
    kw = {}
    if at:
        if kind not in ("depth", "depthtol", "gsts"):
            raise ValueError(f"policy {name!r}: an update interval (@K) applies to the steppers depth, depthtol and gsts only")
        try:
            kw["interval"] = int(interval)
        except ValueError:
            raise ValueError(f"policy {name!r}: interval must be an integer, got {interval!r}") from None
        if kw["interval"] < 1:  # (DepthTimeStepper's automatic interval is its default: no @K)
            raise ValueError(f"policy {name!r}: interval must be >= 1, got {kw['interval']}")
    if kind not in KINDS:
        raise ValueError(f"policy must be one of {sorted(KINDS)} (optionally :value), got {name!r}")
    cls = KINDS[kind]
    if not sep:
        if issubclass(cls, _Fixed):
            raise ValueError(f"policy {kind!r} needs a factor, e.g. {kind}:0.5")
        if cls is DepthTol:
            raise ValueError(f"policy {kind!r} needs a collisionTolerance, e.g. {kind}:0.01")
        return cls(**kw)
    try:
        v = float(value)
    except ValueError:
        raise ValueError(f"policy {name!r}: value must be a number, got {value!r}") from None
    return cls(v, **kw)


def parse_list(names):
    """Policies from a comma-separated string or an iterable of names."""
    if isinstance(names, str):
        names = [n for n in names.split(",") if n.strip()]
    return [parse(n) for n in names]


# The benchmark suite's policy comparison
STANDARD = ("depth", "depth:0.95", "depth:0.8", "gsts", "gsts:0.5", "rayleigh:1", "rayleigh:0.4", "rayleigh:0.2",
            "pwave:1", "pwave:0.5", "pwave:0.3")
# DepthTimeStepper asked for an accuracy: collisionTolerance 0.1, 0.01, 0.001
TOLERANCES = ("depthtol:0.1", "depthtol:0.01", "depthtol:0.001")
# fixed fractions of the measured limit: the oracle ("fewest steps any stable fixed step needs")
ORACLE = ("fixed:0.99", "fixed:0.9", "fixed:0.8")
