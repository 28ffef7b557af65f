"""Drake systems of the grasp estimator (one ``LeafSystem`` per behaviour, Table 2).

Each system is a ``TemplateSystem`` over ``float``, ``AutoDiffXd`` and
``symbolic.Expression``, so a Diagram of them converts with
``ToAutoDiffXd()`` / ``ToSymbolic()``. A system's calc method calls the math
core (:mod:`drake_grasp.behaviours`); it never re-implements an equation.

Ports (sizes: ``n`` contacts, ``d`` coordinates per contact, ``m`` wrench
elements; contact vectors are the (n, d) arrays flattened row by row):

* :class:`ForceClosureBehaviour_` / :class:`MomentClosureBehaviour_`:
  inputs ``psi`` (n d) and ``task_wrench`` (m); outputs ``gradient`` (n d,
  the regulator slopes of Eq 22 / Eq 28), ``error`` (1, Eq 17 / Eq 26) and
  ``target`` (n d, the minimizers psi_k*).
* :class:`LuceCompositionSystem_`: inputs ``error_fc``, ``error_mc``,
  ``gradient_fc``, ``gradient_mc``; outputs ``gradient`` (Eq 36) and
  ``activations`` (2: A_FC, A_MC, Eq 34–35).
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

from .behaviours import (
    DEFAULT_DENOMINATOR_FLOOR,
    LuceParameters,
    composite_gradient,
    control_step,
    force_closure,
    make_composition,
    moment_closure,
)
from .estimation import EstimatorParameters
from .scalar import try_float_values

#: Defaults of the integrator's gain and stopping rule: the estimator's.
_ESTIMATOR_DEFAULTS = EstimatorParameters()


def _declare_behaviour_ports(system, num_contacts, coordinate_dim, wrench_dim, evaluate):
    """Ports shared by the behaviour systems; ``evaluate(psi, task)`` -> RegulatorOutput.

    The behaviour is evaluated once per context into a cache entry that the
    three outputs read.
    """
    size = num_contacts * coordinate_dim
    shape = (num_contacts, coordinate_dim)
    system._psi_port = system.DeclareVectorInputPort("psi", size)
    system._task_port = system.DeclareVectorInputPort("task_wrench", wrench_dim)

    def calc_cache(context, value):
        psi = system._psi_port.Eval(context).reshape(shape)
        value.set_value(evaluate(psi, system._task_port.Eval(context)))

    system._evaluation = system.DeclareCacheEntry(
        "behaviour evaluation",
        ValueProducer(allocate=lambda: AbstractValue.Make(object()), calc=calc_cache),
        {system._psi_port.ticket(), system._task_port.ticket()},
    )
    tickets = {system._evaluation.ticket()}
    system.DeclareVectorOutputPort(
        "gradient", size,
        lambda context, out: out.SetFromVector(system._evaluation.Eval(context).gradient.reshape(-1)),
        tickets)
    system.DeclareVectorOutputPort(
        "error", 1,
        lambda context, out: out.SetFromVector(np.atleast_1d(system._evaluation.Eval(context).error)),
        tickets)
    system.DeclareVectorOutputPort(
        "target", size,
        lambda context, out: out.SetFromVector(system._evaluation.Eval(context).target.reshape(-1)),
        tickets)


@TemplateSystem.define("ForceClosureBehaviour_")
def ForceClosureBehaviour_(T):
    class Impl(LeafSystem_[T]):
        """The force-closure behaviour (Eq 16–24, App B) as a system."""

        def _construct(self, num_contacts, coordinate_dim=1, wrench_dim=3,
                       floor=DEFAULT_DENOMINATOR_FLOOR, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self.num_contacts = int(num_contacts)
            self.coordinate_dim = int(coordinate_dim)
            self.wrench_dim = int(wrench_dim)
            self.floor = float(floor)
            _declare_behaviour_ports(
                self, self.num_contacts, self.coordinate_dim, self.wrench_dim,
                lambda psi, task: force_closure(psi, task, self.floor))

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.num_contacts, other.coordinate_dim, other.wrench_dim,
                            other.floor, converter=converter)

    return Impl


ForceClosureBehaviour = ForceClosureBehaviour_[None]


@TemplateSystem.define("MomentClosureBehaviour_")
def MomentClosureBehaviour_(T):
    class Impl(LeafSystem_[T]):
        """The moment-closure behaviour (Eq 25–28) as a system.

        ``reference``: optional float (n,) angles on which the faces are chosen
        (fixed discrete choice, needed for symbolic evaluation); by default
        they are chosen on the float values of ``psi`` at every evaluation.
        """

        def _construct(self, obj, num_contacts, floor=DEFAULT_DENOMINATOR_FLOOR, reference=None,
                       converter=None):
            LeafSystem_[T].__init__(self, converter)
            self.object = obj
            self.num_contacts = int(num_contacts)
            self.floor = float(floor)
            self.reference = None if reference is None else np.asarray(reference, dtype=float)
            _declare_behaviour_ports(
                self, self.num_contacts, obj.coordinate_dim, obj.wrench_dim,
                lambda psi, task: moment_closure(self.object, psi, task, self.floor, self.reference))

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.object, other.num_contacts, other.floor, other.reference,
                            converter=converter)

    return Impl


MomentClosureBehaviour = MomentClosureBehaviour_[None]


@TemplateSystem.define("LuceCompositionSystem_")
def LuceCompositionSystem_(T):
    class Impl(LeafSystem_[T]):
        """The wrench-closure composition by Luce's rule (Eq 32–36, App D).

        A composition that needs the contact configuration (the improved
        variant, ``needs_configuration``) also has the inputs ``psi`` (n d)
        and ``task_wrench`` (m) and needs ``obj`` (and optionally the fixed
        facet ``reference`` angles).
        """

        def _construct(self, num_contacts, coordinate_dim=1, variant="published",
                       luce=LuceParameters(), obj=None, reference=None, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self.num_contacts = int(num_contacts)
            self.coordinate_dim = int(coordinate_dim)
            self.variant = variant
            self.luce = luce
            self.object = obj
            self.reference = None if reference is None else np.asarray(reference, dtype=float)
            self.composition = make_composition(variant, luce)
            size = self.num_contacts * self.coordinate_dim
            self._shape = (self.num_contacts, self.coordinate_dim)
            self._error_fc = self.DeclareVectorInputPort("error_fc", 1)
            self._error_mc = self.DeclareVectorInputPort("error_mc", 1)
            self._gradient_fc = self.DeclareVectorInputPort("gradient_fc", size)
            self._gradient_mc = self.DeclareVectorInputPort("gradient_mc", size)
            inputs = [self._error_fc, self._error_mc, self._gradient_fc, self._gradient_mc]
            self._psi = self._task = None
            if getattr(self.composition, "needs_configuration", False):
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
                "activations", 2,
                lambda context, out: out.SetFromVector(self._evaluation.Eval(context)[0]), tickets)

        def _calc(self, context, value):
            g_fc = self._gradient_fc.Eval(context).reshape(self._shape)
            g_mc = self._gradient_mc.Eval(context).reshape(self._shape)
            extra = {}
            if self._psi is not None:
                extra["configuration"] = (self.object, self._psi.Eval(context).reshape(self._shape),
                                          self._task.Eval(context), self.reference)
            a_fc, a_mc = self.composition.activations(
                self._error_fc.Eval(context)[0], self._error_mc.Eval(context)[0], g_fc, g_mc, **extra)
            gradient = composite_gradient(a_fc, g_fc, g_mc).reshape(-1)
            value.set_value((np.array([a_fc, a_mc]), gradient))

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.num_contacts, other.coordinate_dim, other.variant,
                            other.luce, other.object, other.reference, converter=converter)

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
