"""Drake systems of the grasp estimator (one ``LeafSystem`` per behaviour, Table 2).

Each system is a ``TemplateSystem`` over ``float``, ``AutoDiffXd`` and
``symbolic.Expression``, so a Diagram of them converts with
``ToAutoDiffXd()`` / ``ToSymbolic()``. A system's calc method calls the math
core (:mod:`drake_grasp.behaviours`, :mod:`drake_grasp.composition`); it never re-implements an equation.

Ports (sizes: ``n`` contacts, ``d`` coordinates per contact, ``m`` wrench
elements; contact vectors are the (n, d) arrays flattened row by row):

* :class:`BehaviourSystem_` (any :class:`~drake_grasp.behaviours.NamedBehaviour`),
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
  measured configuration, e.g. fingertips projected on the object); outputs
  ``psi`` and ``status`` (2: steps taken, converged flag).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem_, ValueProducer
from pydrake.systems.scalar_conversion import TemplateSystem

from .behaviours import FORCE_CLOSURE, MOMENT_CLOSURE, WRENCH_CLOSURE_BEHAVIOURS
from .composition import LuceParameters, composite_gradient, control_step, make_composition
from .estimation import EstimatorParameters
from .regulators import DEFAULT_DENOMINATOR_FLOOR
from .scalar import try_float_values

#: Defaults of the integrator's gain and stopping rule: the estimator's.
_ESTIMATOR_DEFAULTS = EstimatorParameters()


@TemplateSystem.define("BehaviourSystem_")
def BehaviourSystem_(T):
    class Impl(LeafSystem_[T]):
        """A behaviour (a :class:`~drake_grasp.behaviours.NamedBehaviour`) as a system.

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
            LeafSystem_[T].__init__(self, converter)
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
            Impl._construct(self, other.behaviour, other.object, other.num_contacts, other.floor, other.reference,
                            other.coordinate_dim, other.wrench_dim, converter=converter)

    return Impl


BehaviourSystem = BehaviourSystem_[None]


@TemplateSystem.define("ForceClosureBehaviour_")
def ForceClosureBehaviour_(T):
    class Impl(BehaviourSystem_[T]):
        """The force-closure behaviour (Eq 16–24, App B) as a system: :class:`BehaviourSystem_`
        of :data:`~drake_grasp.behaviours.FORCE_CLOSURE` (no object needed)."""

        def _construct(self, num_contacts, coordinate_dim=1, wrench_dim=3,
                       floor=DEFAULT_DENOMINATOR_FLOOR, converter=None):
            BehaviourSystem_[T]._construct(self, FORCE_CLOSURE, None, num_contacts, floor, None, coordinate_dim,
                                           wrench_dim, converter=converter)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.num_contacts, other.coordinate_dim, other.wrench_dim,
                            other.floor, converter=converter)

    return Impl


ForceClosureBehaviour = ForceClosureBehaviour_[None]


@TemplateSystem.define("MomentClosureBehaviour_")
def MomentClosureBehaviour_(T):
    class Impl(BehaviourSystem_[T]):
        """The moment-closure behaviour (Eq 25–31) as a system: :class:`BehaviourSystem_` of
        :data:`~drake_grasp.behaviours.MOMENT_CLOSURE` on ``obj``."""

        def _construct(self, obj, num_contacts, floor=DEFAULT_DENOMINATOR_FLOOR, reference=None,
                       converter=None):
            BehaviourSystem_[T]._construct(self, MOMENT_CLOSURE, obj, num_contacts, floor, reference,
                                           converter=converter)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.object, other.num_contacts, other.floor, other.reference,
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
        facet ``reference`` angles).

        Args:
            num_contacts, coordinate_dim: n and d.
            variant, luce, gains: the composition (:func:`~drake_grasp.composition.make_composition`).
            obj, reference: the object and the facet reference (the improved variant).
            behaviours: the :class:`~drake_grasp.behaviours.NamedBehaviour` s composed, in order.
        """

        def _construct(self, num_contacts, coordinate_dim=1, variant="published",
                       luce=LuceParameters(), obj=None, reference=None,
                       behaviours=WRENCH_CLOSURE_BEHAVIOURS, gains=None, converter=None):
            LeafSystem_[T].__init__(self, converter)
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
            inputs = self._errors + self._gradients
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
            activations = self.composition.activations(errors, gradients, **extra)
            gradient = composite_gradient(activations, gradients).reshape(-1)
            value.set_value((np.array(activations), gradient))

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.num_contacts, other.coordinate_dim, other.variant, other.luce,
                            other.object, other.reference, other.behaviours, other.gains, converter=converter)

    return Impl


LuceCompositionSystem = LuceCompositionSystem_[None]


@TemplateSystem.define("ContactConfigurationIntegrator_")
def ContactConfigurationIntegrator_(T):
    class Impl(LeafSystem_[T]):
        """Holds the contact configuration psi; one periodic update is one control step.

        ``psi <- psi + Delta psi`` with ``Delta psi = -K_WC gradient`` (Eq 37).
        The second state group is ``(steps, converged)``: after a step with
        ``max |Delta psi| < tolerance`` (decided on float values) or after
        ``max_steps`` steps the state holds. If ``psi_measured`` is connected
        the step is taken from the measured configuration. ``gain``,
        ``tolerance`` and ``max_steps`` default to
        :class:`~drake_grasp.estimation.EstimatorParameters`' values.
        """

        def _construct(self, num_contacts, coordinate_dim=1, gain=_ESTIMATOR_DEFAULTS.gain,
                       tolerance=_ESTIMATOR_DEFAULTS.tolerance, max_steps=_ESTIMATOR_DEFAULTS.max_steps,
                       period=1.0, psi0=None, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self.num_contacts = int(num_contacts)
            self.coordinate_dim = int(coordinate_dim)
            self.gain = float(gain)
            self.tolerance = float(tolerance)
            self.max_steps = int(max_steps)
            self.period = float(period)
            size = self.num_contacts * self.coordinate_dim
            self.psi0 = np.zeros(size) if psi0 is None else np.asarray(psi0, dtype=float).reshape(size)
            self._psi_state = self.DeclareDiscreteState(self.psi0)
            self._status_state = self.DeclareDiscreteState(np.zeros(2))
            self._gradient_port = self.DeclareVectorInputPort("gradient", size)
            self._measured_port = self.DeclareVectorInputPort("psi_measured", size)
            self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._update)
            self.DeclareStateOutputPort("psi", self._psi_state)
            self.DeclareStateOutputPort("status", self._status_state)

        def _update(self, context, discrete_state):
            status = context.get_discrete_state(self._status_state).CopyToVector()
            status_values = try_float_values(status)
            if status_values is not None and (status_values[1] > 0.5 or status_values[0] >= self.max_steps):
                return
            if self._measured_port.HasValue(context):
                base = self._measured_port.Eval(context)
            else:
                base = context.get_discrete_state(self._psi_state).CopyToVector()
            step = control_step(self._gradient_port.Eval(context), self.gain)
            discrete_state.get_mutable_vector(self._psi_state).SetFromVector(base + step)
            step_values = try_float_values(step)
            small = step_values is not None and float(np.max(np.abs(step_values))) < self.tolerance
            discrete_state.get_mutable_vector(self._status_state).SetFromVector(
                np.array([status[0] + 1.0, 1.0 if small else 0.0], dtype=status.dtype))

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.num_contacts, other.coordinate_dim, other.gain,
                            other.tolerance, other.max_steps, other.period, other.psi0,
                            converter=converter)

    return Impl


ContactConfigurationIntegrator = ContactConfigurationIntegrator_[None]
