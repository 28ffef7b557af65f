"""``drake-grasp simulate``: the grasp estimator in the loop with the hand,
the arm and the object in a MultibodyPlant (Fig 14-15), and whether the grasp
holds (gravity, Coulomb friction, perturbation wrenches)."""

from __future__ import annotations

import json
from pathlib import Path


def register(subparsers):
    parser = subparsers.add_parser(
        "simulate",
        help="grasp in the loop: estimator + manipulability reflex driving the hand/arm (Fig 14-15)",
        description=(
            "Run force closure, moment closure and their composition for the contacts of the engaged "
            "fingers, concurrently with the manipulability reflex, driving the hand/arm in a MultibodyPlant; "
            "then squeeze, take the table away and check that the object stays in the hand."
        ),
    )
    parser.add_argument("--object", required=True, help="catalog object (see `drake-grasp objects`)")
    parser.add_argument("--fingers", type=int, choices=(2, 3, 4), required=True, help="engaged digits")
    parser.add_argument("--seed", type=int, default=None,
                        help="perturb the initial contact angles by N(0, 0.2 rad) with this seed "
                             "(default: the nominal initial contacts)")
    parser.add_argument("--no-hold", action="store_true", help="skip the hold and perturbation test")
    parser.add_argument("--out", type=Path, default=None, help="directory for Fig 15 and the JSON result")
    parser.add_argument("--html", type=Path, default=None, help="write a self-contained Meshcat recording")
    parser.add_argument("--meshcat", action="store_true", help="show the run live in Meshcat (localhost)")
    parser.add_argument("--json", action="store_true", help="print the results as one JSON object")
    parser.set_defaults(handler=run)


def run(args) -> int:
    import numpy as np

    from drake_grasp.objects import catalog_names, get_object

    try:
        get_object(args.object)
    except (KeyError, ValueError):
        raise ValueError(f"unknown object {args.object!r}; choose one of: {', '.join(catalog_names())}")
    from drake_grasp.hand.grasp import INITIAL_CONTACT_ANGLES, run_grasp

    theta0 = np.array(INITIAL_CONTACT_ANGLES[args.fingers])
    if args.seed is not None:
        theta0 = theta0 + np.random.default_rng(args.seed).normal(0.0, 0.2, theta0.shape)
    meshcat = None
    if args.meshcat or args.html:
        from pydrake.geometry import Meshcat

        meshcat = Meshcat()
        if args.meshcat:
            print(f"Meshcat: {meshcat.web_url()}", flush=True)
    result = run_grasp(args.object, args.fingers, theta0=theta0, meshcat=meshcat,
                       record_html=args.html is not None, test_hold=not args.no_hold)
    report = result.to_dict()
    report["seed"] = args.seed
    if args.html:
        args.html.parent.mkdir(parents=True, exist_ok=True)
        args.html.write_text(result.html)
        report["html"] = str(args.html)
    if args.out:
        from drake_grasp.hand.figures import figure_grasp, save

        path = save(figure_grasp(result), args.out / f"fig15_{args.object}_{args.fingers}.png")
        report["figures"] = [str(path)]
        (args.out / f"simulate_{args.object}_{args.fingers}.json").write_text(json.dumps(report, indent=2))
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(f"{args.object}, {args.fingers} fingers: {'converged' if report['converged'] else 'not converged'} "
              f"in {report['steps']} steps, eps_S = {report['epsilon']:.3g}")
        print(f"  fingertip tracking     {report['fingertip_drift_mm']:.3g} mm")
        print(f"  M_sys                  {report['m_sys_before']:.6g} -> {report['m_sys_after']:.6g}")
        if not args.no_hold:
            print(f"  held                   {report['held']} (displacement {report['displacement_mm']:.3g} mm, "
                  f"rotation {report['rotation_deg']:.3g} deg)")
        print(f"  real-time factor       {report['real_time_factor']:.2f}")
        for path in report.get("figures", []):
            print(f"  wrote {path}")
    return 0
