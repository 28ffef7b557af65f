"""``drake-grasp objects``: list the catalog (the paper's Fig 8)."""

from __future__ import annotations

from drake_grasp.commands.common import non_empty, print_json, writable_folder


def register(subparsers) -> None:
    parser = subparsers.add_parser("objects", help="list the catalog objects",
                                   description="List the catalog objects of the paper's Fig 8.")
    parser.add_argument("--json", action="store_true", help="print a JSON list")
    parser.add_argument("--out", type=non_empty, default=None, metavar="DIR", help="also write objects.json into DIR")
    parser.add_argument("--solids", action="store_true",
                        help="list the solids instead (cube, box, tetrahedron, octahedron, sphere, prisms)")
    parser.set_defaults(handler=run)


def run(args) -> int:
    from drake_grasp.geometry.catalog import catalog

    if args.out is not None:
        writable_folder(args.out, "--out")
    if getattr(args, "solids", False):
        from drake_grasp.geometry.catalog import solids_catalog

        objects = [obj.to_dict() for obj in solids_catalog()]
    else:
        objects = [obj.to_dict() | {"faces": obj.num_faces} for obj in catalog()]
    if args.out is not None:
        from drake_grasp.base.io import atomic_write_json, ensure_directory

        atomic_write_json(ensure_directory(args.out) / "objects.json", objects)
    if args.json:
        print_json(objects)
        return 0
    width = max([20] + [len(item["name"]) for item in objects])
    print(f"{'name':{width}s} {'faces':>5s} {'rotations':>9s} {'mirror':>6s} {'L (m)':>8s}")
    for item in objects:
        rotations = "inf" if item["rotation_order"] == 0 else str(item["rotation_order"])
        print(f"{item['name']:{width}s} {item['faces']:5d} {rotations:>9s} "
              f"{'yes' if item['has_reflection'] else 'no':>6s} {item['moment_arm']:8.4f}")
    return 0
