"""Builders of the grasp-estimator Diagram (Fig 14, the wrench-closure branch).

``build_estimator_diagram`` wires the behaviours (force closure and moment
closure), the Luce composition and the contact-configuration integrator,
with loggers of psi, each behaviour's error (``error_fc``, ``error_mc``) and
the activations at every control step; ``simulate_estimator`` runs it with
Drake's ``Simulator`` until the integrator reports convergence.

``add_wrench_closure`` adds the behaviours and the composition to any
builder (e.g. the hand/arm Diagram) and returns their ports;
``add_regrasp_supervisor`` adds the regrasp supervisor between them and a
contact-configuration integrator (when the parameters give it relocations,
``build_estimator_diagram`` does).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from drake_grasp.model.behaviours import behaviours_of
from drake_grasp.model.estimation_types import (
    EstimateResult,
    EstimatorParameters,
    RegraspRecord,
    Trajectory,
    contact_configuration,
    contact_faces,
)
from drake_grasp.model.sufficiency import sufficiency
from drake_grasp.systems.behaviour_systems import (BehaviourSystem, ContactConfigurationIntegrator, IntegratorStatus,
                                                   LuceCompositionSystem, RegraspSupervisorSystem)
from drake_grasp.base.wrench import exact_wrench


@dataclass(kw_only=True)
class WrenchClosureSystems:
    """The systems added by :func:`add_wrench_closure`.

    Attributes:
        behaviours: the behaviour systems by key (``"fc"``, ``"mc"``), in order.
        composition: the composition system.
        task_wrench: the source of the task bias.
    """

    behaviours: dict
    composition: object
    task_wrench: object

    @property
    def force_closure(self):
        return self.behaviours["fc"]

    @property
    def moment_closure(self):
        return self.behaviours["mc"]

    @property
    def psi_inputs(self):
        """The ``psi`` input ports to connect: every behaviour's, and the composition's when it
        needs the configuration (the improved variant)."""
        ports = tuple(system.GetInputPort("psi") for system in self.behaviours.values())
        if self.composition.HasInputPort("psi"):
            ports += (self.composition.GetInputPort("psi"),)
        return ports

    @property
    def gradient_output(self):
        return self.composition.GetOutputPort("gradient")


def add_wrench_closure(builder: DiagramBuilder, obj, num_contacts: int, parameters: EstimatorParameters,
                       reference=None, behaviours=None, gains=None) -> WrenchClosureSystems:
    """Add the behaviours (force and moment closure), their composition and a task-wrench source
    to ``builder``.

    Each behaviour is a :class:`~drake_grasp.systems.behaviour_systems.BehaviourSystem` named after it
    (``force_closure``, ``moment_closure``) whose ``error`` and ``gradient`` feed the
    composition's ``error_<key>`` and ``gradient_<key>``; ``gains`` (one ``(K_i, b_i)`` per
    behaviour) replace the two of ``parameters.luce`` (:class:`~drake_grasp.model.composition.LuceComposition`).
    ``behaviours`` default to the composition's (:func:`~drake_grasp.model.behaviours.behaviours_of`).
    With a relocation budget (``parameters.relocation_budget``) the composition has the input
    ``strength_bias`` (:func:`add_regrasp_supervisor` connects it). The caller connects a contact configuration to ``psi_inputs`` and uses ``gradient_output``.
    """
    if behaviours is None:
        behaviours = behaviours_of(parameters.composition())
    d, m = obj.coordinate_dim, obj.wrench_dim
    task = builder.AddNamedSystem("task_wrench", ConstantVectorSource(parameters.task_wrench_for(obj)))
    systems = {behaviour.key: builder.AddNamedSystem(
        behaviour.name, BehaviourSystem(behaviour, obj, num_contacts, floor=parameters.floor, reference=reference,
                                        coordinate_dim=d, wrench_dim=m))
        for behaviour in behaviours}
    composition = builder.AddNamedSystem(
        "wrench_closure_composition",
        LuceCompositionSystem(num_contacts, d, parameters.variant, parameters.luce, obj,  # obj: positional
                              reference=reference, behaviours=behaviours, gains=gains,
                              strength_bias=bool(parameters.relocation_budget)))
    if composition.HasInputPort("task_wrench"):
        builder.Connect(task.get_output_port(), composition.GetInputPort("task_wrench"))
    for key, system in systems.items():
        builder.Connect(task.get_output_port(), system.GetInputPort("task_wrench"))
        builder.Connect(system.GetOutputPort("gradient"), composition.GetInputPort(f"gradient_{key}"))
        builder.Connect(system.GetOutputPort("error"), composition.GetInputPort(f"error_{key}"))
    return WrenchClosureSystems(behaviours=systems, composition=composition, task_wrench=task)


def add_regrasp_supervisor(builder: DiagramBuilder, obj, num_contacts: int, parameters: EstimatorParameters,
                           systems: WrenchClosureSystems, integrator, psi_source, period: float = 1.0, psi0=None,
                           excluded_faces=(), least_motion=False, reach=None):
    """Add the regrasp supervisor (:class:`~drake_grasp.systems.behaviour_systems.RegraspSupervisorSystem`, named
    ``regrasp_supervisor``) between the composition and a contact-configuration integrator.

    Connects ``psi_source`` (the configuration the behaviours see) and the integrator's
    ``status`` and the moment-closure behaviour's ``error`` to the supervisor; the composition's
    ``gradient`` to it and its ``gradient`` to the integrator; its ``strength_bias`` to the
    composition and its ``relocated_psi`` and ``relocations`` to the integrator. The caller
    must not connect the composition's ``gradient`` to the integrator. ``excluded_faces``: faces
    no contact is moved onto (a hand's loop: the one the solid rests on); ``least_motion``: moved
    contacts bound for one face go to its places in the order that moves them least
    (:class:`~drake_grasp.model.regrasp.RegraspSupervisor`); ``reach``: a check of candidate
    relocations (:class:`~drake_grasp.systems.behaviour_systems.RegraspSupervisorSystem`; the caller connects its
    ``reach_input``).
    """
    supervisor = builder.AddNamedSystem(
        "regrasp_supervisor",
        RegraspSupervisorSystem(obj, num_contacts, parameters, tuple(systems.behaviours[key].behaviour
                                                                     for key in systems.behaviours),
                                period=period, psi0=psi0, excluded_faces=excluded_faces, least_motion=least_motion,
                                reach=reach))
    builder.Connect(psi_source, supervisor.GetInputPort("psi"))
    builder.Connect(integrator.GetOutputPort("status"), supervisor.GetInputPort("status"))
    builder.Connect(systems.behaviours["mc"].GetOutputPort("error"), supervisor.GetInputPort("error_mc"))
    builder.Connect(systems.gradient_output, supervisor.GetInputPort("gradient"))
    builder.Connect(supervisor.GetOutputPort("gradient"), integrator.GetInputPort("gradient"))
    builder.Connect(supervisor.GetOutputPort("strength_bias"), systems.composition.GetInputPort("strength_bias"))
    builder.Connect(supervisor.GetOutputPort("relocated_psi"), integrator.GetInputPort("relocated_psi"))
    builder.Connect(supervisor.GetOutputPort("relocations"), integrator.GetInputPort("relocations"))
    return supervisor


@dataclass(kw_only=True)
class EstimatorDiagram:
    """The estimator Diagram and the handles a caller needs.

    One control step (Eq 37) is one periodic update of the integrator, every ``period``
    seconds of simulated time: after your own ``Simulator.AdvanceTo(t)`` the integrator's
    ``status`` output is ``(steps, converged)`` (it holds still once converged or at
    ``parameters.max_steps``), its ``psi`` output the (n d,) contact coordinates, and
    :meth:`logs` every logged step.

    Attributes:
        diagram: the Drake ``Diagram``, named ``grasp_estimator``.
        systems: the behaviours and their composition (``WrenchClosureSystems``: ``behaviours``
            by key, ``composition``, ``psi_inputs``, ``gradient_output``).
        integrator: the ``ContactConfigurationIntegrator``, named ``contact_configuration``:
            outputs ``psi`` (n d,) rad and ``status`` ``(steps, converged)``.
        loggers: ``{name: VectorLogSink}`` for ``psi``, ``error_fc``, ``error_mc`` and
            ``activations``, one sample per control step (empty without loggers).
        object: the object.
        parameters: the :class:`~drake_grasp.model.estimation_types.EstimatorParameters`.
        period: s of simulated time between control steps (1 s by default: ``AdvanceTo(t)``
            runs at most ``t / period`` steps).
        supervisor: the regrasp supervisor system, or None.
    """

    diagram: object
    systems: WrenchClosureSystems
    integrator: object
    loggers: dict
    object: object
    parameters: EstimatorParameters
    period: float
    supervisor: object = None

    def logs(self, root_context) -> dict:
        """``{name: (times, data)}`` of every logger for this root context: times (k,) s and
        data (size, k), one column per logged control step."""
        return {name: (log.FindLog(root_context).sample_times(), log.FindLog(root_context).data())
                for name, log in self.loggers.items()}


def build_estimator_diagram(obj, theta0, parameters: EstimatorParameters | None = None,
                            period: float = 1.0, reference=None, with_loggers: bool = True
                            ) -> EstimatorDiagram:
    """Build the estimator Diagram for ``obj`` starting from ``theta0``.

    Args:
        obj: the object.
        theta0: initial contact angles, (n,) (solids: (n, 2)).
        parameters: estimator parameters.
        period: time between control steps (one periodic update each), s.
        reference: optional fixed float angles for the moment-closure face choice.
        with_loggers: log psi, errors and activations every step.
    """
    parameters = parameters or EstimatorParameters()
    psi0 = contact_configuration(obj, theta0)
    if psi0.ndim != 2:
        raise ValueError("the Diagram runs one trial: theta0 must be (n,) angles")
    n, d = psi0.shape
    builder = DiagramBuilder()
    systems = add_wrench_closure(builder, obj, n, parameters, reference)
    integrator = builder.AddNamedSystem(
        "contact_configuration",
        ContactConfigurationIntegrator(n, d, gain=parameters.gain, tolerance=parameters.tolerance,
                                       max_steps=parameters.max_steps, period=period, psi0=psi0.reshape(-1),
                                       step_measure=parameters.composition().step_measure))
    for port in systems.psi_inputs:
        builder.Connect(integrator.GetOutputPort("psi"), port)
    supervisor = None
    if parameters.relocation_budget:
        supervisor = add_regrasp_supervisor(builder, obj, n, parameters, systems, integrator,
                                            integrator.GetOutputPort("psi"), period=period, psi0=psi0)
    else:
        builder.Connect(systems.gradient_output, integrator.GetInputPort("gradient"))
    loggers = {}
    if with_loggers:
        sources = {"psi": integrator.GetOutputPort("psi")}
        sources.update({f"error_{key}": system.GetOutputPort("error") for key, system in systems.behaviours.items()})
        sources["activations"] = systems.composition.GetOutputPort("activations")
        for name, port in sources.items():
            logger = LogVectorOutput(port, builder, publish_period=period)
            logger.set_name(f"log_{name}")
            loggers[name] = logger
    diagram = builder.Build()
    diagram.set_name("grasp_estimator")
    return EstimatorDiagram(diagram=diagram, systems=systems, integrator=integrator, loggers=loggers, object=obj,
                            parameters=parameters, period=period, supervisor=supervisor)


def simulate_estimator(obj, theta0, parameters: EstimatorParameters | None = None,
                       period: float = 1.0) -> EstimateResult:
    """Run the estimator Diagram with ``Simulator`` until convergence or the step cap.

    Returns the same :class:`~drake_grasp.model.estimation_types.EstimateResult` as
    :func:`drake_grasp.estimator.loop.estimate`, with the logged trajectory.
    """
    parameters = parameters or EstimatorParameters()
    handles = build_estimator_diagram(obj, theta0, parameters, period)
    diagram, integrator, supervisor = handles.diagram, handles.integrator, handles.supervisor
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    integrator_context = integrator.GetMyContextFromRoot(root)
    status_port = integrator.GetOutputPort("status")

    def monitor(root_context):
        status = IntegratorStatus(status_port.Eval(integrator.GetMyContextFromRoot(root_context)))
        if status.converged or status.steps >= parameters.max_steps:
            if supervisor is None or supervisor.GetOutputPort("finished").Eval(
                    supervisor.GetMyContextFromRoot(root_context))[0]:
                return EventStatus.ReachedTermination(integrator, "converged")
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    simulator.Initialize()
    # Each relocation takes two updates without a step (the decision, the reset); the last
    # decision one more.
    simulator.AdvanceTo(period * (parameters.max_steps + 2 * parameters.relocation_budget + 2))
    status = IntegratorStatus(status_port.Eval(integrator_context))
    n, d = integrator.num_contacts, obj.coordinate_dim
    psi_final = integrator.GetOutputPort("psi").Eval(integrator_context).reshape(n, d)
    logs = handles.logs(root)
    task = handles.parameters.task_wrench_for(obj)
    keys = tuple(handles.systems.behaviours)
    psi_log = logs["psi"][1].T.reshape(-1, n, d)
    trajectory = Trajectory(psi_log, np.stack([logs[f"error_{key}"][1][0] for key in keys], axis=-1),
                            logs["activations"][1].T, keys)

    def final(system, port):
        return system.GetOutputPort(port).Eval(system.GetMyContextFromRoot(root))

    regrasp = None
    if supervisor is not None:
        tally = final(supervisor, "tally").astype(int)
        regrasp = RegraspRecord(**{name: np.asarray(value) for name, value in zip(RegraspRecord.FIELDS, tally)})

    return EstimateResult(
        object_name=obj.name,
        psi_initial=contact_configuration(obj, theta0),
        psi_final=psi_final,
        steps=np.asarray(int(status.steps)),
        converged=np.asarray(bool(status.converged)),
        epsilon=np.asarray(sufficiency(exact_wrench(obj, psi_final[None]).w, task)[0]),
        errors=np.array([final(system, "error")[0] for system in handles.systems.behaviours.values()]),
        activations=np.asarray(final(handles.systems.composition, "activations")),
        faces=contact_faces(obj, psi_final),
        parameters=parameters,
        trajectory=trajectory,
        keys=keys,
        regrasp=regrasp,
    )
