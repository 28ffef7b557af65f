"""The normalized variant (regulators divided by their curvature, steps on the sphere) and the
regrasp supervisor: its decisions, its budget, its independence from the best-residual table,
the Diagram against the batched loop, and the command line."""

import json

import numpy as np
import pytest

from drake_grasp.model import evaluation
from drake_grasp.model.behaviours import (
    balanced_curvature,
    force_closure,
    moment_closure,
    normalized_force_closure,
    normalized_moment_closure,
)
from drake_grasp.geometry.catalog import get_object
from drake_grasp.cli import main
from drake_grasp.model.composition import LuceComposition, luce_activations, offset_activations
from drake_grasp.systems.diagrams import simulate_estimator
from drake_grasp.model.estimation_types import contact_step_lengths
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.estimator.loop import estimate
from drake_grasp.model.evaluation import (
    best_residual,
    face_assignment_residual,
    face_surface_extent,
    placement_residual,
    reaches_best_residual,
)
from drake_grasp.experiments.batch import initial_contact_configurations
from drake_grasp.experiments.grasp_types import canonical_grasp_types
from drake_grasp.geometry.polygons import ConvexPolygon
from drake_grasp.model.regrasp import HOLD_BIAS, RegraspSupervisor, nearest_in_extent, unit_forces_adding_to
from scalar_helpers import assert_one_line_error, autodiff_array, values

#: A trapezoid the tests build, on which two contacts often end on its slanted sides.
TRAPEZOID = ConvexPolygon([[0.0, 0.0], [0.1, 0.0], [0.07, 0.05], [0.02, 0.05]], name="test_trapezoid")
#: From here the estimator alone ends on the slanted sides (faces 1 and 3), not on the parallel ones.
WORSE_START = [3.22, 5.97]


# ----------------------------------------------------------------------------
# The normalized regulators.


def test_normalized_moment_closure_moves_a_fixed_fraction_of_the_way(rng):
    obj = get_object("irregular_pentagon")
    psi = rng.uniform(0, 2 * np.pi, (3, 1))
    published, normalized = moment_closure(obj, psi, np.zeros(3)), normalized_moment_closure(obj, psi, np.zeros(3))
    np.testing.assert_array_equal(normalized.gradient, published.delta)
    np.testing.assert_array_equal(normalized.target, published.target)
    assert normalized.error == published.error


def test_normalized_force_closure_divides_by_the_floored_curvature(rng):
    n = 4
    psi = np.stack([rng.uniform(0, 2 * np.pi, n), rng.uniform(-1.2, 1.2, n)], axis=-1)
    published, normalized = force_closure(psi, np.zeros(6)), normalized_force_closure(psi, np.zeros(6))
    ratio = published.gradient / normalized.gradient
    # The curvature R of each coordinate's sinusoid, floored at 2/n^2: R = 2 excess / (2 sin^2(delta/2)) / 2.
    curvature = published.excess / (2 * np.sin(0.5 * published.delta) ** 2)
    np.testing.assert_allclose(ratio, np.maximum(curvature, balanced_curvature(n)), rtol=1e-9)
    np.testing.assert_array_equal(normalized.target, published.target)


def test_normalized_regulators_are_scalar_generic(rng):
    obj = get_object("cube")
    psi = np.array([[0.3, 0.2], [2.0, -0.4], [4.0, 0.9]])
    float_out = normalized_moment_closure(obj, psi, np.zeros(6))
    autodiff_out = normalized_moment_closure(obj, autodiff_array(psi), np.zeros(6), reference=psi)
    np.testing.assert_allclose(values(autodiff_out.gradient), float_out.gradient, atol=1e-12)
    fc = normalized_force_closure(autodiff_array(psi), np.zeros(6))
    np.testing.assert_allclose(values(fc.gradient), normalized_force_closure(psi, np.zeros(6)).gradient, atol=1e-12)


def test_steps_on_the_sphere_discount_theta_near_a_pole():
    psi = np.array([[0.0, 0.0], [1.0, 0.5 * np.pi - 1e-3]])
    step = np.array([[0.1, 0.0], [0.1, 0.0]])
    np.testing.assert_allclose(contact_step_lengths(psi, step, "coordinates"), [0.1, 0.1])
    np.testing.assert_allclose(contact_step_lengths(psi, step, "sphere"), [0.1, 1e-4], rtol=1e-6)
    assert contact_step_lengths(psi[:, :1], step[:, :1], "sphere").tolist() == [0.1, 0.1]


def test_the_normalized_variant_takes_fewer_steps_to_the_same_grasps_on_the_cube():
    obj = get_object("cube")
    psi0 = initial_contact_configurations(obj, 3, 40, 0)
    published = estimate(obj, psi0, EstimatorParameters(variant="published"))
    normalized = estimate(obj, psi0, EstimatorParameters(variant="normalized"))
    assert normalized.converged.all() and published.converged.all()
    assert np.all(normalized.steps < published.steps)
    assert normalized.steps.mean() < 0.3 * published.steps.mean()
    same = np.array([a == b for a, b in zip(canonical_grasp_types(obj, normalized.faces),
                                            canonical_grasp_types(obj, published.faces))])
    assert same.mean() >= 0.9
    # Where the grasps are of the same type the normalized one is as good (or better: converged further).
    assert np.all(normalized.epsilon[same] <= published.epsilon[same] + 1e-4)
    # Three contacts on a cube reach at best the force bound 1/9 (two opposite faces and a third).
    at_bound = lambda result: int(np.sum(result.epsilon <= 1 / 9 + 1e-4))
    assert at_bound(normalized) >= at_bound(published)


# ----------------------------------------------------------------------------
# Offsets of the strengths, face placements and the facet model of an assignment.


def test_strength_offsets_are_luce_with_shifted_strengths_and_hold_a_face_choice():
    composition = LuceComposition()
    errors = [np.array([0.004, 0.02]), np.array([0.1, 0.3])]
    offsets = [np.array([0.7, -0.3]), np.array([0.0, 0.2])]
    shifted = luce_activations([g + b for g, b in zip(composition.strengths(errors), offsets)])
    np.testing.assert_allclose(composition.activations(errors, bias=offsets), shifted, atol=1e-15)
    held = composition.activations(errors, bias=[np.full(2, HOLD_BIAS), np.zeros(2)])
    assert held[0].tolist() == [0.0, 0.0] and held[1].tolist() == [1.0, 1.0]
    assert offset_activations([0.25, 0.75]) == [0.25, 0.75]


def test_face_placements_bound_the_faces():
    polygon = get_object("trapezoid")
    for face in range(polygon.num_faces):
        assert tuple(polygon.face_placement(face).extent[:, 0]) == pytest.approx(face_surface_extent(polygon, face), abs=1e-15)
    assert polygon.adjacent_faces(0) == (1, 3)
    cube = get_object("cube")
    placement = cube.face_placement(0)
    assert np.allclose(np.abs(placement.extent), 0.04) and len(cube.adjacent_faces(0)) == 4
    cylinder = get_object("prism_circle")
    side = cylinder.face_placement(0, [0.0, 1.0, 0.0])
    assert side.theta0 == pytest.approx(0.5 * np.pi) and cylinder.adjacent_faces(1) == (0,)
    with pytest.raises(ValueError, match="direction"):
        cylinder.face_placement(0)


def test_the_facet_model_of_an_assignment_in_extents_equals_the_bounded_least_squares():
    obj = get_object("irregular_pentagon")
    for faces in ((0, 2, 3), (1, 1, 4), (0, 2, 3, 4)):
        boxed = face_assignment_residual(obj, faces)
        in_extents = placement_residual(obj, [obj.face_placement(f) for f in faces])
        assert in_extents.residual == pytest.approx(boxed.residual, abs=1e-8)
        assert obj.contact_faces(boxed.psi).tolist() == list(faces)
        assert obj.contact_faces(in_extents.psi).tolist() == list(faces)


def test_unit_forces_and_the_nearest_point_of_an_extent():
    pair = unit_forces_adding_to(np.array([1.0, 0.0, 0.0]), 2, None)
    np.testing.assert_allclose(pair[0] + pair[1], [1.0, 0.0, 0.0], atol=1e-12)
    assert all(np.linalg.norm(f) == pytest.approx(1.0) for f in pair)
    square = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    np.testing.assert_allclose(nearest_in_extent([0.2, 0.3], square), [0.2, 0.3])
    np.testing.assert_allclose(nearest_in_extent([3.0, 0.5], square), [1.0, 0.5])
    np.testing.assert_allclose(nearest_in_extent([0.5], np.array([[-0.1], [0.2]])), [0.2])


# ----------------------------------------------------------------------------
# The supervisor.


def test_the_supervisor_reaches_the_best_face_set_where_the_estimator_alone_does_not():
    best = best_residual(TRAPEZOID, 2)
    alone = estimate(TRAPEZOID, WORSE_START, EstimatorParameters(variant="normalized"))
    assert not reaches_best_residual(alone.epsilon, best.residual)
    assert tuple(sorted(alone.faces)) not in best.assignments
    supervised = estimate(TRAPEZOID, WORSE_START, EstimatorParameters(variant="regrasp"))
    assert reaches_best_residual(supervised.epsilon, best.residual)
    assert tuple(sorted(supervised.faces)) in best.assignments
    assert 1 <= int(supervised.regrasp.relocations) <= 2
    assert int(supervised.regrasp.moved_contacts) <= 2 * int(supervised.regrasp.relocations)


def test_a_decision_relocates_one_or_two_contacts_onto_a_better_face_set():
    supervisor = RegraspSupervisor(TRAPEZOID)
    alone = estimate(TRAPEZOID, WORSE_START, EstimatorParameters(variant="normalized"))
    decision = supervisor.decide(alone.psi_final, alone.epsilon_mc)
    relocation = decision.relocation
    assert relocation is not None and 1 <= len(relocation.contacts) <= 2 and decision.candidates >= 1
    assert relocation.predicted < alone.epsilon_mc - 1e-4
    kept = [k for k in range(2) if k not in relocation.contacts]
    np.testing.assert_array_equal(relocation.psi[kept], alone.psi_final[kept])
    assert TRAPEZOID.contact_faces(relocation.psi)[list(relocation.contacts)].tolist() == list(relocation.faces)
    assert set(relocation.kinds) <= {"slide", "lift"}
    # At the best grasp nothing improves: no relocation.
    best = estimate(TRAPEZOID, relocation.psi, EstimatorParameters(variant="normalized"))
    assert supervisor.decide(best.psi_final, best.epsilon_mc).relocation is None


def test_an_admissible_predicate_keeps_the_supervisor_to_the_relocations_it_accepts():
    supervisor = RegraspSupervisor(TRAPEZOID)
    alone = estimate(TRAPEZOID, WORSE_START, EstimatorParameters(variant="normalized"))
    free = supervisor.decide(alone.psi_final, alone.epsilon_mc)
    assert free.relocation is not None and free.refused == 0 and not free.declined
    # A predicate that accepts everything changes nothing; it is asked about the decision.
    asked = []
    accepted = supervisor.decide(alone.psi_final, alone.epsilon_mc, lambda r: asked.append(r) or True)
    same = [(r.contacts, r.faces, r.kinds, r.predicted, r.psi.tolist()) for r in
            (accepted.relocation, free.relocation, asked[-1] if asked else free.relocation)]
    assert asked and same[0] == same[1] == same[2]
    assert (accepted.candidates, accepted.refused) == (free.candidates, 0)
    # Refusing the free choice: another improving relocation, or none (declined).
    refused = free.relocation

    def not_that_one(relocation):
        return not (relocation.contacts == refused.contacts and np.array_equal(relocation.psi, refused.psi))

    other = supervisor.decide(alone.psi_final, alone.epsilon_mc, not_that_one)
    assert other.refused >= 1
    if other.relocation is not None:
        assert not_that_one(other.relocation) and other.relocation.predicted < alone.epsilon_mc - 1e-4
    else:
        assert other.declined
    # Refusing every candidate: no relocation, declined, each improving candidate counted.
    none = supervisor.decide(alone.psi_final, alone.epsilon_mc, lambda relocation: False)
    assert none.relocation is None and none.declined and none.refused >= other.refused
    assert none.counts().tolist()[:4] == [0, 0, 0, 0]
    # Where nothing improves the predicate is never asked and nothing is declined.
    best = estimate(TRAPEZOID, refused.psi, EstimatorParameters(variant="normalized"))
    untouched = supervisor.decide(best.psi_final, best.epsilon_mc, lambda relocation: pytest.fail("asked"))
    assert untouched.relocation is None and not untouched.declined


def test_relocations_never_exceed_the_budget():
    obj = get_object("irregular_pentagon")
    psi0 = initial_contact_configurations(obj, 4, 24, 0)
    free = estimate(obj, psi0, EstimatorParameters(variant="regrasp"))
    assert free.regrasp.relocations.max() >= 2
    one = estimate(obj, psi0, EstimatorParameters(variant="regrasp", regrasp=1))
    assert one.regrasp.relocations.max() == 1 and one.regrasp.relocations.min() >= 0
    none = estimate(obj, psi0, EstimatorParameters(variant="regrasp", regrasp=0))
    assert none.regrasp is None
    normalized = estimate(obj, psi0, EstimatorParameters(variant="normalized"))
    np.testing.assert_array_equal(none.psi_final, normalized.psi_final)


def test_the_supervisor_never_reads_the_best_residual_table(monkeypatch):
    def forbidden(*args, **kwargs):
        raise AssertionError("the supervisor read the exhaustive best-residual table")

    best = best_residual(TRAPEZOID, 2)
    monkeypatch.setattr(evaluation, "best_residual", forbidden)
    supervised = estimate(TRAPEZOID, [WORSE_START, [0.5, 2.5]], EstimatorParameters(variant="regrasp"))
    diagram = simulate_estimator(TRAPEZOID, WORSE_START, EstimatorParameters(variant="regrasp"))
    assert reaches_best_residual(supervised.epsilon, best.residual).all()
    assert reaches_best_residual(diagram.epsilon, best.residual)


@pytest.mark.parametrize("name, start", [("test", WORSE_START),
                                         ("cube", [[0.538, -0.947], [1.488, -0.134], [5.035, -0.042],
                                                   [3.658, -0.748]])])
def test_the_diagram_equals_the_loop_with_the_supervisor(name, start):
    obj = TRAPEZOID if name == "test" else get_object(name)
    parameters = EstimatorParameters(variant="regrasp")
    loop = estimate(obj, start, parameters)
    diagram = simulate_estimator(obj, start, parameters)
    assert int(diagram.steps) == int(loop.steps) and bool(diagram.converged) == bool(loop.converged)
    np.testing.assert_allclose(diagram.psi_final, loop.psi_final, atol=1e-12, rtol=0)
    assert diagram.regrasp.record(lambda a: a) == loop.regrasp.record(lambda a: a)
    assert diagram.record() == loop.record()


def test_the_integrator_takes_no_step_while_paused():
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource

    from drake_grasp.systems.behaviour_systems import ContactConfigurationIntegrator

    builder = DiagramBuilder()
    integrator = builder.AddSystem(ContactConfigurationIntegrator(2, 1, psi0=[0.1, 0.2]))
    gradient = builder.AddSystem(ConstantVectorSource(np.array([1.0, -1.0])))
    paused = builder.AddSystem(ConstantVectorSource(np.ones(1)))
    builder.Connect(gradient.get_output_port(), integrator.GetInputPort("gradient"))
    builder.Connect(paused.get_output_port(), integrator.GetInputPort("paused"))
    simulator = Simulator(builder.Build())
    root = simulator.get_mutable_context()
    own = integrator.GetMyContextFromRoot(root)
    simulator.AdvanceTo(3.5)
    np.testing.assert_array_equal(integrator.GetOutputPort("psi").Eval(own), [0.1, 0.2])
    assert integrator.GetOutputPort("status").Eval(own).tolist() == [0.0, 0.0]
    paused.get_mutable_source_value(paused.GetMyMutableContextFromRoot(root)).SetFromVector(np.zeros(1))
    simulator.AdvanceTo(4.5)  # one update: one step of -K_WC gradient
    np.testing.assert_allclose(integrator.GetOutputPort("psi").Eval(own), [0.0, 0.3])


# ----------------------------------------------------------------------------
# The command line.


def test_estimate_with_a_budget_reports_the_relocations(capsys):
    assert main(["estimate", "--vertices", "0,0 0.1,0 0.07,0.05 0.02,0.05", "--theta0", "3.22,5.97",
                 "--regrasp", "1", "--variant", "normalized", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["relocations"] == 1 and record["relocation_budget"] == 1
    assert sorted(record["faces"]) == [0, 2]


def test_experiment_with_the_regrasp_variant_writes_its_table(tmp_path, capsys):
    assert main(["experiment", "--objects", "trapezoid", "--contacts", "2", "--trials", "4", "--variant",
                 "published", "regrasp", "--regrasp", "2", "--skip-figures", "--quiet", "--json",
                 "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    results = json.loads((tmp_path / "results.json").read_text())
    supervised = [r for r in results["trials"] if r["variant"] == "regrasp"]
    assert supervised and all(0 <= r["relocations"] <= 2 for r in supervised)
    assert all("relocations" not in r for r in results["trials"] if r["variant"] == "published")
    assert results["parameters"]["regrasp"]["relocation_budget"] == 2
    assert "relocations (max)" in (tmp_path / "regrasp.md").read_text()


def test_a_budget_without_the_regrasp_variant_gets_one_line(tmp_path):
    assert_one_line_error(["experiment", "--objects", "square", "--contacts", "2", "--trials", "2", "--regrasp",
                           "2", "--out", str(tmp_path), "--quiet"], "regrasp")
