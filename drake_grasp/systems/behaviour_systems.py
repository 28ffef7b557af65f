"""Drake systems of the grasp estimator (one ``LeafSystem`` per behaviour, Table 2).

Each system is a ``TemplateSystem`` over ``float``, ``AutoDiffXd`` and
``symbolic.Expression``, so a Diagram of them converts with
``ToAutoDiffXd()`` / ``ToSymbolic()``. A system's calc method calls the math
core (:mod:`drake_grasp.model.behaviours`, :mod:`drake_grasp.model.composition`); it never re-implements an equation.

Ports (sizes: ``n`` contacts, ``d`` coordinates per contact, ``m`` wrench
elements; contact vectors are the (n, d) arrays flattened row by row):

* :class:`BehaviourSystem_` (any :class:`~drake_grasp.model.behaviours.NamedBehaviour`),
  and its two instances :class:`ForceClosureBehaviour_` / :class:`MomentClosureBehaviour_`:
  inputs ``psi`` (n d) and ``task_wrench`` (m); outputs ``gradient`` (n d,
  the regulator slopes of Eq 22 / Eq 28), ``error`` (1, Eq 17 / Eq 26) and
  ``target`` (n d, the minimizers psi_k*).
* :class:`LuceCompositionSystem_`: inputs ``error_<key>`` and
  ``gradient_<key>`` of each behaviour (``error_fc``, ``error_mc``,
  ``gradient_fc``, ``gradient_mc``); outputs ``gradient`` (Eq 36) and
  ``activations`` (one per behaviour: A_FC, A_MC, Eq 34–35).
* :class:`ContactConfigurationIntegrator_`: discrete state psi; one periodic
  update is one control step (Eq 37) of all n contacts; input ``gradient``
  and an optional ``psi_measured`` (when connected, the step starts from the
  measured configuration, e.g. fingertips projected on the object); optional
  ``relocated_psi`` (n d) and ``relocations`` (1): when the count exceeds the
  relocations applied, the update sets psi to ``relocated_psi`` instead of a
  step (a relocation of the regrasp supervisor); an optional ``paused`` (1)
  holds it while nonzero; outputs ``psi`` and ``status``
  (:data:`IntegratorStatus`: steps taken, converged flag).
* :class:`RegraspSupervisorSystem` (float only): the regrasp supervisor
  (:mod:`drake_grasp.model.regrasp`) with discrete events; inputs ``psi``,
  ``status`` (the integrator's), ``error_mc`` (the moment-closure behaviour's
  error) and ``gradient`` (the composition's); outputs ``gradient`` (with the
  contacts held on their faces), ``strength_bias`` (one per behaviour, for the
  composition), ``relocated_psi`` and ``relocations`` (for the integrator),
  ``moving`` (n, :class:`ContactMotion` of each contact in the last
  relocation: 0 stays, 1 slides, 2 is lifted and placed), ``tally`` (the fields of
  :class:`~drake_grasp.model.estimation_types.RegraspRecord`) and ``finished`` (1).
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np
from pydrake.common.containers import namedview
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, LeafSystem_, ValueProducer
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_grasp.model.behaviours import FORCE_CLOSURE, MOMENT_CLOSURE, WRENCH_CLOSURE_BEHAVIOURS
from drake_grasp.model.composition import LuceParameters, composite_gradient, control_step, make_composition
from drake_grasp.model.estimation_types import EstimatorParameters, RegraspRecord, largest_contact_step
from drake_grasp.model.regrasp import HOLD_BIAS, RegraspSupervisor
from drake_grasp.model.regulators import DEFAULT_DENOMINATOR_FLOOR
from drake_grasp.base.scalar import try_float_values

#: Defaults of the integrator's gain and stopping rule: the estimator's.
_ESTIMATOR_DEFAULTS = EstimatorParameters()

#: The integrator's ``status`` (its second discrete state group and its output): the steps
#: taken and the converged flag (1 once a step was below the tolerance, else 0).
IntegratorStatus = namedview("IntegratorStatus", ["steps", "converged"])

#: The regrasp supervisor's ``flags`` state group: a relocation is pending (set until the
#: integrator has applied it) and the supervisor has finished (1 each, else 0).
SupervisorFlags = namedview("SupervisorFlags", ["pending", "finished"])

#: The held face of a contact while no face is held (the supervisor's ``held_faces`` before
#: its first relocation).
NO_FACE = -1


class ContactMotion(IntEnum):
    """How a contact moves in a relocation: the values of the supervisor's ``moving`` output."""

    STAYS = 0
    SLIDES = 1
    LIFTS = 2  # lifted and placed


def optional_input(port, context, unconnected=None):
    """The value of an optional input ``port`` in ``context``, or ``unconnected`` when nothing is
    connected to it (nor a value fixed): the one way an optional input is read. Each optional
    input states in its system's docstring what the system does when it is unconnected."""
    return port.Eval(context) if port.HasValue(context) else unconnected


@TemplateSystem.define("BehaviourSystem_")
def BehaviourSystem_(T):
    class Impl(LeafSystem_[T]):
        """A behaviour (a :class:`~drake_grasp.model.behaviours.NamedBehaviour`) as a system.

        Inputs ``psi`` (n d) and ``task_wrench`` (m); outputs ``gradient`` (n d,
        the regulator slopes), ``error`` (1) and ``target`` (n d, the
        minimizers psi_k*). The behaviour is evaluated once per context into a
        cache entry that the three outputs read.

        Args:
            behaviour: the named behaviour.
            obj: the object (None for a behaviour that does not use it, with
                ``coordinate_dim`` and ``wrench_dim`` given); positional, as
                Drake's ``TemplateSystem`` keeps the keyword ``obj`` for itself.
            num_contacts: n.
            floor: denominator floor of the regulator, rad.
            reference: optional float (n, d) coordinates on which facets are
                chosen (a fixed discrete choice, needed for symbolic
                evaluation); by default they are chosen on the float values
                of ``psi`` at every evaluation.
            coordinate_dim, wrench_dim: d and m (default: the object's).
        """

        def _construct(self, behaviour, obj, num_contacts, floor=DEFAULT_DENOMINATOR_FLOOR, reference=None,
                       coordinate_dim=None, wrench_dim=None, converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            if obj is None and (coordinate_dim is None or wrench_dim is None):
                raise ValueError(f"the {behaviour.name} system needs the object or both of "
                                 "coordinate_dim and wrench_dim")
            self.behaviour = behaviour
            self.object = obj
            self.num_contacts = int(num_contacts)
            self.coordinate_dim = int(obj.coordinate_dim if coordinate_dim is None else coordinate_dim)
            self.wrench_dim = int(obj.wrench_dim if wrench_dim is None else wrench_dim)
            self.floor = float(floor)
            self.reference = None if reference is None else np.asarray(reference, dtype=float)
            size = self.num_contacts * self.coordinate_dim
            self._shape = (self.num_contacts, self.coordinate_dim)
            self._psi_port = self.DeclareVectorInputPort("psi", size)
            self._task_port = self.DeclareVectorInputPort("task_wrench", self.wrench_dim)
            self._evaluation = self.DeclareCacheEntry(
                "behaviour evaluation",
                ValueProducer(allocate=lambda: AbstractValue.Make(object()), calc=self._calc),
                {self._psi_port.ticket(), self._task_port.ticket()},
            )
            tickets = {self._evaluation.ticket()}
            self.DeclareVectorOutputPort(
                "gradient", size,
                lambda context, out: out.SetFromVector(self._evaluation.Eval(context).gradient.reshape(-1)),
                tickets)
            self.DeclareVectorOutputPort(
                "error", 1,
                lambda context, out: out.SetFromVector(np.atleast_1d(self._evaluation.Eval(context).error)),
                tickets)
            self.DeclareVectorOutputPort(
                "target", size,
                lambda context, out: out.SetFromVector(self._evaluation.Eval(context).target.reshape(-1)),
                tickets)

        def _calc(self, context, value):
            psi = self._psi_port.Eval(context).reshape(self._shape)
            value.set_value(self.behaviour(self.object, psi, self._task_port.Eval(context), self.floor,
                                           self.reference))

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.behaviour, other.object, other.num_contacts, floor=other.floor,
                            reference=other.reference, coordinate_dim=other.coordinate_dim,
                            wrench_dim=other.wrench_dim, converter=converter)

    return Impl


BehaviourSystem = BehaviourSystem_[None]


@TemplateSystem.define("ForceClosureBehaviour_")
def ForceClosureBehaviour_(T):
    class Impl(BehaviourSystem_[T]):
        """The force-closure behaviour (Eq 16–24, App B) as a system: :class:`BehaviourSystem_`
        of :data:`~drake_grasp.model.behaviours.FORCE_CLOSURE` (no object needed)."""

        def _construct(self, num_contacts, coordinate_dim=1, wrench_dim=3,
                       floor=DEFAULT_DENOMINATOR_FLOOR, converter=None):
            BehaviourSystem_[T].__init__(self, FORCE_CLOSURE, None, num_contacts, floor, None, coordinate_dim,
                                         wrench_dim, converter=converter)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.num_contacts, coordinate_dim=other.coordinate_dim,
                            wrench_dim=other.wrench_dim, floor=other.floor, converter=converter)

    return Impl


ForceClosureBehaviour = ForceClosureBehaviour_[None]


@TemplateSystem.define("MomentClosureBehaviour_")
def MomentClosureBehaviour_(T):
    class Impl(BehaviourSystem_[T]):
        """The moment-closure behaviour (Eq 25–31) as a system: :class:`BehaviourSystem_` of
        :data:`~drake_grasp.model.behaviours.MOMENT_CLOSURE` on ``obj``."""

        def _construct(self, obj, num_contacts, floor=DEFAULT_DENOMINATOR_FLOOR, reference=None,
                       converter=None):
            BehaviourSystem_[T].__init__(self, MOMENT_CLOSURE, obj, num_contacts, floor, reference,
                                         converter=converter)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.object, other.num_contacts, floor=other.floor, reference=other.reference,
                            converter=converter)

    return Impl


MomentClosureBehaviour = MomentClosureBehaviour_[None]


@TemplateSystem.define("LuceCompositionSystem_")
def LuceCompositionSystem_(T):
    class Impl(LeafSystem_[T]):
        """The composition of behaviours by Luce's rule (Eq 32–36, App D).

        Inputs ``error_<key>`` (1) and ``gradient_<key>`` (n d) for each
        behaviour (``error_fc``, ``error_mc``, ``gradient_fc``, ``gradient_mc``
        for the wrench-closure pair); outputs ``gradient`` (n d, Eq 36) and
        ``activations`` (one per behaviour, Eq 34–35). A composition that
        needs the contact configuration (the improved variant,
        ``needs_configuration``) also has the inputs ``psi`` (n d) and
        ``task_wrench`` (m) and needs ``obj`` (and optionally the fixed
        facet ``reference`` angles). With ``strength_bias`` (a supervisor's, e.g.
        the regrasp supervisor's) it has the input ``strength_bias`` (one per
        behaviour), optional: when connected, it offsets the behaviours' strengths
        (:func:`~drake_grasp.model.composition.offset_activations`); unconnected, no offset.

        Args:
            num_contacts, coordinate_dim: n and d.
            variant, luce, gains: the composition (:func:`~drake_grasp.model.composition.make_composition`).
            obj, reference: the object and the facet reference (the improved variant).
            behaviours: the :class:`~drake_grasp.model.behaviours.NamedBehaviour` s composed, in order.
            strength_bias: declare the input ``strength_bias``.
        """

        def _construct(self, num_contacts, coordinate_dim=1, variant="published",
                       luce=LuceParameters(), obj=None, reference=None,
                       behaviours=WRENCH_CLOSURE_BEHAVIOURS, gains=None, strength_bias=False, converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            self.num_contacts = int(num_contacts)
            self.coordinate_dim = int(coordinate_dim)
            self.variant = variant
            self.luce = luce
            self.gains = gains
            self.object = obj
            self.reference = None if reference is None else np.asarray(reference, dtype=float)
            self.behaviours = tuple(behaviours)
            self.composition = make_composition(variant, luce, gains)
            if self.composition.num_behaviours != len(self.behaviours):
                raise ValueError(f"the composition has gains for {self.composition.num_behaviours} "
                                 f"behaviours, {len(self.behaviours)} given")
            size = self.num_contacts * self.coordinate_dim
            self._shape = (self.num_contacts, self.coordinate_dim)
            self._errors = [self.DeclareVectorInputPort(f"error_{b.key}", 1) for b in self.behaviours]
            self._gradients = [self.DeclareVectorInputPort(f"gradient_{b.key}", size) for b in self.behaviours]
            self.strength_bias = bool(strength_bias)
            self._bias = self.DeclareVectorInputPort("strength_bias", len(self.behaviours)) \
                if self.strength_bias else None
            inputs = self._errors + self._gradients + ([self._bias] if self.strength_bias else [])
            self._psi = self._task = None
            if self.composition.needs_configuration:
                if obj is None:
                    raise ValueError(f"the {variant} composition needs the object")
                self._psi = self.DeclareVectorInputPort("psi", size)
                self._task = self.DeclareVectorInputPort("task_wrench", obj.wrench_dim)
                inputs += [self._psi, self._task]
            self._evaluation = self.DeclareCacheEntry(
                "composition",
                ValueProducer(allocate=lambda: AbstractValue.Make(object()), calc=self._calc),
                {port.ticket() for port in inputs},
            )
            tickets = {self._evaluation.ticket()}
            self.DeclareVectorOutputPort(
                "gradient", size,
                lambda context, out: out.SetFromVector(self._evaluation.Eval(context)[1]), tickets)
            self.DeclareVectorOutputPort(
                "activations", len(self.behaviours),
                lambda context, out: out.SetFromVector(self._evaluation.Eval(context)[0]), tickets)

        def _calc(self, context, value):
            gradients = [port.Eval(context).reshape(self._shape) for port in self._gradients]
            errors = [port.Eval(context)[0] for port in self._errors]
            extra = {}
            if self._psi is not None:
                extra["configuration"] = (self.object, self._psi.Eval(context).reshape(self._shape),
                                          self._task.Eval(context), self.reference)
            bias = None if self._bias is None else optional_input(self._bias, context)
            if bias is not None:
                extra["bias"] = [float(b) for b in try_float_values(bias)]
            activations = self.composition.activations(errors, gradients, **extra)
            gradient = composite_gradient(activations, gradients).reshape(-1)
            value.set_value((np.array(activations), gradient))

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.num_contacts, coordinate_dim=other.coordinate_dim, variant=other.variant,
                            luce=other.luce, obj=other.object, reference=other.reference,
                            behaviours=other.behaviours, gains=other.gains, strength_bias=other.strength_bias,
                            converter=converter)

    return Impl


LuceCompositionSystem = LuceCompositionSystem_[None]


@TemplateSystem.define("ContactConfigurationIntegrator_")
def ContactConfigurationIntegrator_(T):
    class Impl(LeafSystem_[T]):
        """Holds the contact configuration psi; one periodic update is one control step.

        ``psi <- psi + Delta psi`` with ``Delta psi = -K_WC gradient`` (Eq 37).
        The second state group is :data:`IntegratorStatus` ``(steps, converged)``:
        after a step with ``max |Delta psi| < tolerance`` (decided on float
        values) or after ``max_steps`` steps the state holds. ``gain``,
        ``tolerance`` and ``max_steps`` default to
        :class:`~drake_grasp.model.estimation_types.EstimatorParameters`' values;
        ``step_measure`` is how a step is measured by the stopping rule
        (:func:`~drake_grasp.model.estimation_types.largest_contact_step`). A relocation
        (``relocations`` above the third state group, the relocations applied)
        sets psi to ``relocated_psi`` and clears the converged flag, without a
        step, converged or not.

        Optional inputs (read with :func:`optional_input`), and what an
        unconnected one means:

        * ``psi_measured`` (n d): the step is taken from the measured
          configuration; unconnected, from the state psi;
        * ``relocations`` (1) with ``relocated_psi`` (n d, read only when the
          count rises): unconnected, no relocation;
        * ``paused`` (1): while it is nonzero the update takes no step (and
          counts none), e.g. while a finger is lifted and placed;
          unconnected, never paused.
        """

        def _construct(self, num_contacts, coordinate_dim=1, gain=_ESTIMATOR_DEFAULTS.gain,
                       tolerance=_ESTIMATOR_DEFAULTS.tolerance, max_steps=_ESTIMATOR_DEFAULTS.max_steps,
                       period=1.0, psi0=None, step_measure="coordinates", converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            self.num_contacts = int(num_contacts)
            self.coordinate_dim = int(coordinate_dim)
            self.gain = float(gain)
            self.tolerance = float(tolerance)
            self.max_steps = int(max_steps)
            self.period = float(period)
            self.step_measure = str(step_measure)
            size = self.num_contacts * self.coordinate_dim
            self._shape = (self.num_contacts, self.coordinate_dim)
            self.psi0 = np.zeros(size) if psi0 is None else np.asarray(psi0, dtype=float).reshape(size)
            self._psi_state = self.DeclareDiscreteState(self.psi0)
            self._status_state = self.DeclareDiscreteState(np.zeros(len(IntegratorStatus.get_fields())))
            self._applied_state = self.DeclareDiscreteState(np.zeros(1))
            self._gradient_port = self.DeclareVectorInputPort("gradient", size)
            self._measured_port = self.DeclareVectorInputPort("psi_measured", size)
            self._relocated_port = self.DeclareVectorInputPort("relocated_psi", size)
            self._relocations_port = self.DeclareVectorInputPort("relocations", 1)
            self._paused_port = self.DeclareVectorInputPort("paused", 1)
            self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._update)
            self.DeclareStateOutputPort("psi", self._psi_state)
            self.DeclareStateOutputPort("status", self._status_state)

        def _relocate(self, context, discrete_state, status) -> bool:
            """Apply a pending relocation (True) or not (False)."""
            relocations = optional_input(self._relocations_port, context)
            if relocations is None:
                return False
            count = try_float_values(relocations)
            applied = context.get_discrete_state(self._applied_state).CopyToVector()
            if count is None or count[0] <= try_float_values(applied)[0]:  # counts: whole numbers
                return False
            discrete_state.get_mutable_vector(self._psi_state).SetFromVector(self._relocated_port.Eval(context))
            discrete_state.get_mutable_vector(self._status_state).SetFromVector(
                np.array([status.steps, 0.0 * status.converged], dtype=status[:].dtype))
            discrete_state.get_mutable_vector(self._applied_state).SetFromVector(
                np.array([applied[0] * 0.0 + float(count[0])], dtype=applied.dtype))
            return True

        def _update(self, context, discrete_state):
            status = IntegratorStatus(context.get_discrete_state(self._status_state).CopyToVector())
            if self._relocate(context, discrete_state, status):
                return
            paused = try_float_values(optional_input(self._paused_port, context, np.zeros(1)))
            if paused is not None and bool(paused[0]):
                return
            status_values = try_float_values(status[:])
            if status_values is not None:
                status_values = IntegratorStatus(status_values)
                if bool(status_values.converged) or status_values.steps >= self.max_steps:
                    return
            base = optional_input(self._measured_port, context)
            if base is None:
                base = context.get_discrete_state(self._psi_state).CopyToVector()
            step = control_step(self._gradient_port.Eval(context), self.gain)
            discrete_state.get_mutable_vector(self._psi_state).SetFromVector(base + step)
            step_values, base_values = try_float_values(step), try_float_values(base)
            small = step_values is not None and base_values is not None and float(largest_contact_step(
                base_values.reshape(self._shape), step_values.reshape(self._shape), self.step_measure)) < self.tolerance
            discrete_state.get_mutable_vector(self._status_state).SetFromVector(
                np.array([status.steps + 1.0, 1.0 if small else 0.0], dtype=status[:].dtype))

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.num_contacts, coordinate_dim=other.coordinate_dim, gain=other.gain,
                            tolerance=other.tolerance, max_steps=other.max_steps, period=other.period,
                            psi0=other.psi0, step_measure=other.step_measure, converter=converter)

    return Impl


ContactConfigurationIntegrator = ContactConfigurationIntegrator_[None]


class RegraspSupervisorSystem(LeafSystem):
    """The regrasp supervisor (:mod:`drake_grasp.model.regrasp`) as a system with discrete events (float).

    One periodic discrete update per control step, at the integrator's times (Drake updates
    both from the same context): when the integrator's ``status`` says converged (below
    ``max_steps``) and no relocation is pending, the supervisor decides
    (:meth:`~drake_grasp.model.regrasp.RegraspSupervisor.decide`, from ``psi`` and the
    moment-closure behaviour's ``error_mc``); a relocation raises ``relocations`` and sets
    ``relocated_psi``, which the integrator applies at its next update (clearing its converged
    flag, the supervisor's cue that the relocation is done). No relocation, the budget
    spent or the step cap reached: ``finished``. From the first relocation on it holds the
    face choice: ``strength_bias`` offsets force closure by
    :data:`~drake_grasp.model.regrasp.HOLD_BIAS` and ``gradient`` keeps the contacts on their
    faces (:meth:`~drake_grasp.model.regrasp.RegraspSupervisor.hold_gradient`); before, both
    pass the composition's through (zero offsets).

    Discrete state: ``tally`` (:attr:`~drake_grasp.model.estimation_types.RegraspRecord.FIELDS`),
    ``held_faces`` (n, :data:`NO_FACE` when none), ``relocated_psi`` (n d), ``moving``
    (n, :class:`ContactMotion`) and ``flags`` (:data:`SupervisorFlags`: pending, finished).
    Every input is required (``reach_input`` once declared).

    Args:
        obj: the object.
        num_contacts: n.
        parameters: the estimator's parameters (``gain``, ``max_steps``, the task wrench and
            the budget :attr:`~drake_grasp.model.estimation_types.EstimatorParameters.relocation_budget`).
        behaviours: the composed behaviours (their keys order ``strength_bias``).
        period: the time between updates, s (the integrator's).
        psi0: (n, d) the initial configuration (the initial ``relocated_psi``).
        excluded_faces, least_motion: of the
            :class:`~drake_grasp.model.regrasp.RegraspSupervisor`.
        reach: optional check of a candidate relocation against what carries it out (a hand's
            fingers): a callable ``reach(psi, relocation, u) -> bool`` with an attribute
            ``input_size``; the system then has an input ``reach_input`` (``input_size``), read
            at a decision as ``u``, and passes ``relocation -> reach(psi, relocation, u)`` to
            :meth:`~drake_grasp.model.regrasp.RegraspSupervisor.decide` as its ``admissible``
            predicate (a look-ahead relocation admissible only with budget left for its second
            relocation); and an output ``declined`` (2): the decisions that found no admissible
            improving candidate, and the improving candidates refused. None (default): every
            candidate is admissible.
    """

    def __init__(self, obj, num_contacts, parameters, behaviours, period=1.0, psi0=None, excluded_faces=(),
                 least_motion=False, reach=None):
        super().__init__()
        self.object = obj
        self.num_contacts = int(num_contacts)
        self.coordinate_dim = obj.coordinate_dim
        self.parameters = parameters
        self.budget = parameters.relocation_budget
        self.keys = tuple(b.key for b in behaviours)
        self.supervisor = RegraspSupervisor(obj, parameters.task_wrench_for(obj), excluded_faces=excluded_faces,
                                            least_motion=least_motion)
        n, size = self.num_contacts, self.num_contacts * self.coordinate_dim
        self._shape = (n, self.coordinate_dim)
        start = np.zeros(size) if psi0 is None else np.asarray(psi0, dtype=float).reshape(size)
        self._tally = self.DeclareDiscreteState(np.zeros(len(RegraspRecord.FIELDS)))
        self._held = self.DeclareDiscreteState(np.full(n, float(NO_FACE)))
        self._target = self.DeclareDiscreteState(start)
        self._moving = self.DeclareDiscreteState(np.zeros(n))
        self._flags = self.DeclareDiscreteState(np.zeros(len(SupervisorFlags.get_fields())))
        self._psi = self.DeclareVectorInputPort("psi", size)
        self._status = self.DeclareVectorInputPort("status", 2)
        self._error = self.DeclareVectorInputPort("error_mc", 1)
        self._gradient = self.DeclareVectorInputPort("gradient", size)
        self.DeclareVectorOutputPort("gradient", size, self._held_gradient,
                                     {self._psi.ticket(), self._gradient.ticket(), self.discrete_state_ticket(self._held)})
        self.DeclareVectorOutputPort("strength_bias", len(self.keys), self._strength_bias,
                                     {self.discrete_state_ticket(self._held)})
        self.DeclareStateOutputPort("relocated_psi", self._target)
        self.DeclareVectorOutputPort("relocations", 1,
                                     lambda context, out: out.SetFromVector(
                                         context.get_discrete_state(self._tally).value()[:1]),
                                     {self.discrete_state_ticket(self._tally)})
        self.DeclareStateOutputPort("moving", self._moving)
        self.DeclareStateOutputPort("tally", self._tally)
        self.DeclareVectorOutputPort("finished", 1,
                                     lambda context, out: out.SetFromVector(
                                         [self._flags_of(context).finished]),
                                     {self.discrete_state_ticket(self._flags)})
        self.reach = reach
        if reach is not None:
            self._reach_input = self.DeclareVectorInputPort("reach_input", int(reach.input_size))
            self._declined = self.DeclareDiscreteState(np.zeros(2))
            self.DeclareStateOutputPort("declined", self._declined)
        self.DeclarePeriodicDiscreteUpdateEvent(float(period), 0.0, self._update)

    def _admissible(self, context, psi, remaining):
        """The ``admissible`` predicate of a decision at ``context`` (None without ``reach``): within
        reach, and a look-ahead relocation only with ``remaining`` budget for its second one (its
        first alone may end worse than the grasp it leaves)."""
        if self.reach is None:
            return None
        inputs = self._reach_input.Eval(context)
        return lambda relocation: ((not relocation.lookahead or remaining >= 2)
                                   and bool(self.reach(psi, relocation, inputs)))

    def _held_faces(self, context):
        return context.get_discrete_state(self._held).value().astype(int)

    def _held_gradient(self, context, out):
        gradient = self._gradient.Eval(context)
        faces = self._held_faces(context)
        if faces[0] != NO_FACE:
            gradient = self.supervisor.hold_gradient(self._psi.Eval(context).reshape(self._shape),
                                                     gradient.reshape(self._shape), faces,
                                                     self.parameters.gain).reshape(-1)
        out.SetFromVector(gradient)

    def _strength_bias(self, context, out):
        held = self._held_faces(context)[0] != NO_FACE
        out.SetFromVector([HOLD_BIAS if held and key == "fc" else 0.0 for key in self.keys])

    def _flags_of(self, context) -> SupervisorFlags:
        return SupervisorFlags(context.get_discrete_state(self._flags).value())

    def _update(self, context, discrete_state):
        if self._flags_of(context).finished:
            return
        status = IntegratorStatus(self._status.Eval(context))
        flags = SupervisorFlags(discrete_state.get_mutable_vector(self._flags).get_mutable_value())
        if self._flags_of(context).pending:
            if not status.converged:  # the integrator has applied the relocation
                flags.pending = False
            return
        if status.steps >= self.parameters.max_steps:
            flags.finished = True
            return
        if not status.converged:
            return
        tally = context.get_discrete_state(self._tally).value().copy()
        if tally[0] >= self.budget:
            flags.finished = True
            return
        psi = self._psi.Eval(context).reshape(self._shape)
        decision = self.supervisor.decide(psi, self._error.Eval(context)[0], self._admissible(context, psi, self.budget - tally[0]))
        discrete_state.get_mutable_vector(self._tally).SetFromVector(tally + decision.counts())
        if self.reach is not None:
            declined = context.get_discrete_state(self._declined).value()
            discrete_state.get_mutable_vector(self._declined).SetFromVector(
                declined + [float(decision.declined), float(decision.refused)])
        relocation = decision.relocation
        if relocation is None:
            flags.finished = True
            return
        discrete_state.get_mutable_vector(self._target).SetFromVector(relocation.psi.reshape(-1))
        discrete_state.get_mutable_vector(self._held).SetFromVector(
            self.object.contact_faces(relocation.psi).astype(float))
        moving = np.full(self.num_contacts, float(ContactMotion.STAYS))
        for contact, kind in zip(relocation.contacts, relocation.kinds):
            moving[contact] = ContactMotion.SLIDES if kind == "slide" else ContactMotion.LIFTS
        discrete_state.get_mutable_vector(self._moving).SetFromVector(moving)
        flags.pending = True
