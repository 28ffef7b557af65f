"""The claims registry, the report and the ``drake-grasp convexity`` command."""

import importlib
import json
import re
from pathlib import Path

import pytest

from drake_grasp.claims.findings import VERDICTS, Finding
from drake_grasp.claims.findings import FAILS, HOLDS, HOLDS_ON_REGION, HOLDS_WITH_CORRECTION, UNVERIFIED
from drake_grasp.claims.registry import SECTION_MODULES, all_claims, claim, get_claim
from drake_grasp.claims.report import CHECKPOINT_NAME, markdown_report, source_fingerprint
from drake_grasp.cli import main
from analysis_scripts import analysis_script
from claims_helpers import entries_by_id, full_analysis

ROOT = Path(__file__).resolve().parents[1]

#: Equations the analysis must cover (the paper's derivative, convexity and switching-surface claims).
REQUIRED_EQUATIONS = {str(n) for n in list(range(11, 31)) + list(range(43, 52)) + list(range(56, 65))}


def test_registry_ids_are_unique_and_every_claim_is_described():
    claims = all_claims()
    assert len({c.id for c in claims}) == len(claims) >= 50
    for claim in claims:
        assert claim.statement and claim.method and claim.section
        assert claim.equations and all(isinstance(e, str) for e in claim.equations)
        assert callable(claim.check) and claim.printed is not None


def test_every_claims_module_is_a_section_of_the_registry():
    modules = {path.stem for path in (ROOT / "drake_grasp" / "claims").glob("*_claims.py")}
    assert modules == set(SECTION_MODULES) and len(SECTION_MODULES) == len(modules)


def test_the_package_docstring_lists_the_claims_modules_in_the_registry_order():
    import drake_grasp.claims as package

    listed = [line.split("`.")[1].split("`")[0] for line in package.__doc__.splitlines()
              if line.startswith("* :mod:`.")]
    assert listed == list(SECTION_MODULES)

def test_each_claim_is_registered_on_its_check_beside_its_printed_encoding():
    for entry in all_claims():
        module = entry.check.__module__
        assert module.rsplit(".", 1)[-1] in SECTION_MODULES, entry.id
        printed = entry.printed if isinstance(entry.printed, tuple) else (entry.printed,)
        assert all(p.__module__ == module for p in printed), entry.id


def test_a_second_check_under_a_registered_id_is_refused():
    before = [c.id for c in all_claims()]
    with pytest.raises(ValueError, match="duplicate claim id 'eq45-hessian'"):
        @claim(id="eq45-hessian", section="App A.2", equations=("45",), statement="s", method="m",
               printed=lambda delta: delta)
        def check_eq45_again(printed):
            return Finding(HOLDS, "never registered")
    assert [c.id for c in all_claims()] == before
    assert get_claim("eq45-hessian").check.__name__ == "check_eq45"


def test_running_a_claims_module_again_replaces_its_claims_in_place():
    from drake_grasp.claims import composition_claims

    before = [(c.id, c.check.__module__, c.check.__qualname__) for c in all_claims()]
    importlib.reload(composition_claims)
    assert [(c.id, c.check.__module__, c.check.__qualname__) for c in all_claims()] == before
    assert get_claim("eq58-sigma").check is composition_claims.check_eq58

def test_every_required_equation_has_a_claim():
    covered = {e for c in all_claims() for e in c.equations}
    assert REQUIRED_EQUATIONS <= covered, sorted(REQUIRED_EQUATIONS - covered)


def test_every_claim_got_a_verdict_with_what_it_needs():
    entries = full_analysis().entries
    assert [e["id"] for e in entries] == [c.id for c in all_claims()]
    for entry in entries:
        Finding.from_dict(entry)  # validates the verdict's required fields
        assert entry["verdict"] in VERDICTS
        assert "\n" not in entry["evidence"] and entry["evidence"]
        for key in ("id", "equations", "statement", "method", "verdict", "evidence"):
            assert key in entry
    assert not any(e["verdict"] == UNVERIFIED for e in entries)


def _resolve(dotted: str):
    parts = dotted.split(".")
    for split in range(len(parts), 0, -1):
        try:
            target = importlib.import_module(".".join(parts[:split]))
        except ImportError:
            continue
        for attribute in parts[split:]:
            target = getattr(target, attribute)
        return target
    raise ImportError(dotted)


def test_every_correction_points_to_code_that_exists():
    for entry in full_analysis().entries:
        if entry["verdict"] == HOLDS_WITH_CORRECTION:
            assert entry["used_in"]
        for dotted in entry.get("used_in", ()):
            assert callable(_resolve(dotted)), dotted


def test_verdicts_of_the_printed_errors_derived_by_hand():
    """The verdicts that follow from the derivations (independent of the checks' numbers)."""
    by_id = entries_by_id()
    expected = {
        "eq21-minimizer": HOLDS_WITH_CORRECTION,  # -atan(A/B) is the maximum when B < 0
        "eq29-g-rphi": HOLDS_WITH_CORRECTION,  # d(phi_hat x f)/d r_phi has the other sign
        "eq30-r-phi-star": HOLDS_WITH_CORRECTION,
        "eq45-hessian": HOLDS_WITH_CORRECTION,  # the factor 1/2 of Eq 15 with n = 2
        "eq47-determinant": FAILS,  # det = 0 identically
        "A2-determinant-zero": HOLDS,
        "A2-psd-interval": HOLDS,
        "eq51-quadratic": HOLDS_WITH_CORRECTION,  # the square
        "eq64-sigma-boundary": HOLDS_WITH_CORRECTION,  # a norm is not negative
        "mc-globally-convex": HOLDS,
        "rk-morse": FAILS,  # rotation invariance: H 1 = 0
        "eq20-gradient": HOLDS,
        "eq27-r-theta-star": HOLDS,
    }
    for claim_id, verdict in expected.items():
        assert by_id[claim_id]["verdict"] == verdict, claim_id


#: A number as the report prints it (a sign, digits, a fraction, an exponent).
NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:e[+-]?\d+)?(?![\w])")


def report_differences(fresh: str, committed: str) -> list:
    """Where two reports differ: their words and integers (counts, steps, sizes) exactly, their
    printed decimals beyond one unit of the last digit printed (a value within its measured
    spread of a rounding boundary may print either way; a larger change cannot)."""
    if NUMBER.sub("#", fresh) != NUMBER.sub("#", committed):
        return ["the words differ"]
    out = []
    for a, b in zip(NUMBER.findall(fresh), NUMBER.findall(committed)):
        if a == b:
            continue
        if not any(mark in b for mark in ".e"):
            out.append(f"{a} against {b}")
            continue
        mantissa = b.split("e")[0]
        digits = len(mantissa.split(".")[1]) if "." in mantissa else 0
        unit = 10.0 ** (-digits) * (10.0 ** int(b.split("e")[1]) if "e" in b else 1.0)
        if abs(float(a) - float(b)) > unit * (1 + 1e-9):
            out.append(f"{a} against {b}")
    return out


def test_the_committed_report_and_json_are_in_sync():
    """The analysis run here is the committed one: the JSON's discrete entries (verdicts, classes,
    evidence) exactly and its numbers within their measured spread (analysis/recomputed_rows.py),
    the report's words exactly and its numbers to their last printed digit."""
    rows = analysis_script("recomputed_rows")
    analysis = full_analysis()
    fresh, committed = rows.recompute("claims", analysis=analysis)
    differ = rows.differences("claims", fresh, committed)
    assert not differ, f"{differ[:5]}; regenerate with: drake-grasp convexity --out analysis"
    report = (ROOT / "analysis" / "claims_report.md").read_text()
    differ = report_differences(markdown_report(analysis), report)
    assert not differ, f"{differ[:5]}; regenerate with: drake-grasp convexity --out analysis"


def test_a_report_differs_in_its_words_or_beyond_its_last_digit():
    text = "| `eq1` | 0.123456 | holds | 1.5e-03 | 43 steps |"
    assert not report_differences(text, text)
    assert not report_differences(text.replace("0.123456", "0.123457"), text)  # a rounding boundary
    assert report_differences(text.replace("0.123456", "0.123458"), text)
    assert report_differences(text.replace("1.5e-03", "1.7e-03"), text)
    assert report_differences(text.replace("43 steps", "44 steps"), text)
    assert report_differences(text.replace("holds", "fails"), text)


def test_report_lists_every_verdict_other_than_holds():
    text = markdown_report(full_analysis())
    section = text.split("## Verdicts other than `holds`")[1].split("## Closed loop")[0]
    for entry in full_analysis().entries:
        assert (f"**`{entry['id']}`**" in section) == (entry["verdict"] != HOLDS), entry["id"]
    assert "## Closed loop" in text and "| square | 2 |" in text


def test_command_prints_json_and_writes_the_report(tmp_path, capsys):
    code = main(["convexity", "--claims", "eq45-hessian,eq47-determinant", "--json", "--quiet",
                 "--out", str(tmp_path)])
    assert code == 0
    printed = json.loads(capsys.readouterr().out)
    assert [e["id"] for e in printed] == ["eq45-hessian", "eq47-determinant"]
    assert printed[1]["verdict"] == FAILS and printed[1]["counterexample"]
    assert json.loads((tmp_path / "claims.json").read_text()) == printed
    assert "`eq47-determinant`" in (tmp_path / "claims_report.md").read_text()
    assert not (tmp_path / CHECKPOINT_NAME).exists()


def test_command_prints_a_table(capsys):
    assert main(["convexity", "--claims", "eq45-hessian", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "eq45-hessian" in out and "holds_with_correction" in out and "verdicts:" in out


def test_unknown_claim_is_one_line_and_status_2(capsys):
    assert main(["convexity", "--claims", "no-such-claim", "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no-such-claim" in err[0]


def test_an_interrupted_run_resumes_from_its_checkpoint(tmp_path, capsys):
    entry = {"id": "eq45-hessian", "section": "App A.2", "equations": ["45"], "statement": "s", "method": "m",
             "verdict": HOLDS, "evidence": "restored from the checkpoint"}
    (tmp_path / CHECKPOINT_NAME).write_text(json.dumps(
        {"fingerprint": source_fingerprint(), "claims": {"eq45-hessian": entry}, "closed_loop": None}))
    assert main(["convexity", "--claims", "eq45-hessian", "--json", "--quiet", "--out", str(tmp_path)]) == 0
    assert json.loads(capsys.readouterr().out)[0]["evidence"] == "restored from the checkpoint"
    (tmp_path / CHECKPOINT_NAME).write_text(json.dumps(
        {"fingerprint": source_fingerprint(), "claims": {"eq45-hessian": entry}, "closed_loop": None}))
    assert main(["convexity", "--claims", "eq45-hessian", "--json", "--quiet", "--fresh", "--out", str(tmp_path)]) == 0
    assert json.loads(capsys.readouterr().out)[0]["verdict"] == HOLDS_WITH_CORRECTION
    stale = {"fingerprint": "other sources", "claims": {"eq45-hessian": entry}, "closed_loop": None}
    (tmp_path / CHECKPOINT_NAME).write_text(json.dumps(stale))
    assert main(["convexity", "--claims", "eq45-hessian", "--json", "--quiet", "--out", str(tmp_path)]) == 0
    assert json.loads(capsys.readouterr().out)[0]["verdict"] == HOLDS_WITH_CORRECTION


def test_findings_refuse_a_verdict_without_its_evidence():
    with pytest.raises(ValueError):
        Finding(FAILS, "no counterexample")
    with pytest.raises(ValueError):
        Finding(HOLDS_WITH_CORRECTION, "no correction")
    with pytest.raises(ValueError):
        Finding(HOLDS_ON_REGION, "no region")
    with pytest.raises(ValueError):
        Finding(UNVERIFIED, "no reason")
    with pytest.raises(ValueError):
        Finding("maybe", "not a verdict")


def test_benchmark_script_runs_with_a_tiny_budget(capsys):
    import importlib.util

    spec = importlib.util.spec_from_file_location("bench_claims", ROOT / "analysis" / "bench_claims.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    result = bench.main(["--claims", "eq45-hessian", "--top", "1"])
    assert set(result["timings"]) == {"eq45-hessian"}
    out = capsys.readouterr().out
    assert "1 of the claims (eq45-hessian):" in out and "whole claims analysis" not in out
    assert "not judged on 1 claim" in out
