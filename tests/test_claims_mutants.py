"""The mutation test of the claims: every claim's check catches a wrong version of the code it is about."""

import json
from pathlib import Path
from unittest import mock

import numpy as np
import pytest

from drake_grasp.claims.findings import NUMERICAL, PROOF
from drake_grasp.claims.mutants import MUTANTS, Mutant, mutation_run, patched, references_from_json, unsigned_floor
from drake_grasp.claims.registry import all_claims, get_claim

ROOT = Path(__file__).resolve().parents[1]


def _references():
    return references_from_json(json.loads((ROOT / "analysis" / "claims.json").read_text()))


def test_every_claim_has_a_mutant():
    ids = [c.id for c in all_claims()]
    assert set(ids) <= {m.claim for m in MUTANTS}, sorted(set(ids) - {m.claim for m in MUTANTS})
    assert {m.claim for m in MUTANTS} <= set(ids)


def test_the_mutation_score_is_100_percent_and_no_check_breaks_on_a_mutant():
    run = mutation_run(references=_references())
    missed = [(o.mutant.claim, o.mutant.name, o.outcome) for o in run["outcomes"] if not o.caught]
    assert not missed, missed
    # Caught by another verdict or class, not by a check that raised on the wrong code.
    raised = [(o.mutant.claim, o.mutant.name, o.error) for o in run["outcomes"] if o.error is not None]
    assert not raised, raised
    assert run["score"] == 1.0 and run["total"] == len(MUTANTS)


def test_a_surviving_mutant_is_reported():
    harmless = Mutant("eq17-fc-metric", "eps_S times 1 (no change)", "drake_grasp.model.sufficiency.sufficiency",
                      lambda original: original)
    run = mutation_run([harmless], references=_references())
    assert run["caught"] == 0 and run["score"] == 0.0 and run["per_claim"] == {"eq17-fc-metric": (0, 1)}


def test_patching_restores_every_module_and_the_working_tree_is_untouched():
    import drake_grasp.model.behaviours as behaviours
    import drake_grasp.model.regulators as regulators
    import drake_grasp.base.scalar as scalar

    original = scalar.signed_floor
    sources = {p: p.read_bytes() for p in (ROOT / "drake_grasp").glob("*.py")}
    with patched("drake_grasp.base.scalar.signed_floor", unsigned_floor(original)) as kept:
        assert kept is original
        assert regulators.signed_floor is not original and behaviours.signed_floor is not original
        assert float(regulators.signed_floor(np.array([-5e-7]), 1e-6)[0]) == 1e-6  # the sign dropped
    assert scalar.signed_floor is original and regulators.signed_floor is original
    assert behaviours.signed_floor is original
    assert {p: p.read_bytes() for p in sources} == sources


def test_a_mutant_sees_fresh_caches_and_the_code_keeps_its_own():
    import drake_grasp.claims.force_closure_hessian_claims as hessian_claims

    cached = hessian_claims._minus_cos_certificate
    assert cached().certified
    with patched("drake_grasp.model.sufficiency.sufficiency_hessian", lambda G, H, rho: 0.0 * H):
        assert hessian_claims._minus_cos_certificate is not cached
        assert not hessian_claims._minus_cos_certificate().certified  # computed again, with the mutant
    assert hessian_claims._minus_cos_certificate is cached and cached.cache_info().currsize == 1
    assert cached().certified


@pytest.mark.parametrize("claim_id", ["eq22-floor", "eq22-regulator"])
def test_the_floor_mutant_is_caught_where_the_floor_decides(claim_id):
    with patched("drake_grasp.base.scalar.signed_floor", unsigned_floor(None)):
        finding = get_claim(claim_id).run()
    assert finding.verdict == "fails"
    assert abs(finding.counterexample["offset_from_minimizer"]) < 1e-6  # a grasp within the floor


def test_a_symbolic_step_that_raises_is_not_labelled_proof():
    import drake_grasp.claims.force_closure_gradient_claims as module

    with mock.patch.object(module, "prove_identity", side_effect=ValueError("broken")):
        finding = get_claim("eq20-unimodal").run()
    assert finding.evidence_class == NUMERICAL and "raised" in finding.why_numerical
    assert get_claim("eq20-unimodal").run().evidence_class == PROOF
