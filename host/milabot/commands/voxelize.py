"""`milabot voxelize MESH`: mesh -> solid voxels -> blocks, with a report and output files."""

from __future__ import annotations

import json
import sys
import time

from ..errors import MilabotError


def register(subparsers) -> None:
    from ..blocking.catalogue import HIERARCHICAL, SINGLE_PATTERNS
    from ..meshio import UNITS_MM, UP_AXES
    from ..voxel import DEFAULT_MAX_CELLS, DEFAULT_PITCH_MM

    p = subparsers.add_parser(
        "voxelize",
        help="voxelize a mesh and group the voxels into interlocking blocks",
        description="Voxelize MESH (STL, OBJ, PLY, OFF) at the lattice pitch and cover the voxels "
        "with blocks; print a report and write the structure file, a GLB and a bill of materials.",
    )
    p.add_argument("mesh", metavar="MESH", help="mesh file (.stl, .obj, .ply, .off)")
    p.add_argument(
        "--pitch", type=float, default=DEFAULT_PITCH_MM, help="unit voxel pitch in mm (default 65)"
    )
    p.add_argument(
        "--units", choices=list(UNITS_MM), default="mm", help="units of the mesh file (default mm)"
    )
    p.add_argument("--up", choices=list(UP_AXES), default="z", help="up axis of the mesh file (default z)")
    p.add_argument("--scale", type=float, default=1.0, help="extra scale factor (default 1)")
    p.add_argument(
        "--pattern",
        default=HIERARCHICAL,
        help=f"{HIERARCHICAL} (default) or one block type: {', '.join(SINGLE_PATTERNS)}",
    )
    p.add_argument("--json", action="store_true", help="print the report as one JSON object")
    p.add_argument("-o", "--output", metavar="STRUCTURE_JSON", help="write the structure file")
    p.add_argument("--glb", metavar="OUT_GLB", help="write the blocks, coloured by type, as GLB")
    p.add_argument("--bom", metavar="BOM_CSV", help="write the bill of materials as CSV")
    p.add_argument(
        "--max-cells",
        type=int,
        default=DEFAULT_MAX_CELLS,
        help=f"refuse grids with more cells than this (default {DEFAULT_MAX_CELLS:,})",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.set_defaults(func=run)


def run(args) -> int:
    from tqdm import tqdm

    from ..blocking import block_structure, resolve_type, summarize
    from ..blocking.catalogue import HIERARCHICAL
    from ..blocking.outputs import bom_csv, glb_bytes, write_atomic
    from ..meshio import load_mesh
    from ..voxel import voxelize

    start = time.perf_counter()
    pattern = args.pattern if args.pattern == HIERARCHICAL else resolve_type(args.pattern)
    if args.max_cells <= 0:
        raise MilabotError(f"--max-cells must be positive, not {args.max_cells}")
    show = not args.quiet and sys.stderr.isatty()
    with tqdm(total=3, desc="voxelize", unit="stage", disable=not show, leave=False) as bar:
        bar.set_postfix_str("loading")
        mesh = load_mesh(args.mesh, units=args.units, up=args.up, scale=args.scale)
        bar.update()
        bar.set_postfix_str("voxels")
        grid, report = voxelize(mesh, pitch_mm=args.pitch, max_cells=args.max_cells)
        if report.voxels == 0:
            raise MilabotError(
                f"no cell centre is inside the mesh at pitch {args.pitch:g} mm "
                f"(mesh is {' x '.join(f'{v:.0f}' for v in mesh.extents)} mm): use a smaller --pitch"
            )
        bar.update()
        bar.set_postfix_str("blocks")
        layers = tqdm(total=grid.shape[2], desc="blocks", unit="layer", disable=not show, leave=False)
        stats: dict = {}
        structure = block_structure(grid, pattern=pattern, stats=stats, progress=lambda k: layers.update(1))
        layers.close()
        structure.source = str(args.mesh)
        bar.update()
    summary = summarize(structure)
    volume = report.mesh_volume_mm3
    out = report.to_dict()
    out.update(
        {
            "pattern": pattern,
            "unit_precision": report.precision,
            "precision": summary["covered_voxels"] * grid.pitch_mm**3 / volume,
            "blocks": summary["blocks"],
            "block_count": summary["block_count"],
            "covered_voxels": summary["covered_voxels"],
            "dropped_voxels": stats.get("dropped_voxels", 0),
            "interlock": summary["interlock"],
            "interlock_above_floor": summary["interlock_above_floor"],
            "overhangs": summary["overhangs"],
            "unconnected_blocks": summary["unconnected"],
            "mass_g": summary["mass_g"],
            "solver": {k: v for k, v in stats.items() if k != "dropped_voxels"},
            "seconds": time.perf_counter() - start,
        }
    )
    # Build every output in memory first: a failure leaves no file behind.
    glb = glb_bytes(structure) if args.glb else None
    bom = bom_csv(structure) if args.bom else None
    if args.output:
        structure.save(args.output)
    if glb is not None:
        write_atomic(args.glb, glb)
    if bom is not None:
        write_atomic(args.bom, bom)
    out["seconds"] = time.perf_counter() - start
    if args.json:
        print(json.dumps(out))
    elif not args.quiet:
        _print_summary(out)
    return 0


def _print_summary(r: dict) -> None:
    nx, ny, nz = r["grid"]
    print(f"grid {nx} x {ny} x {nz} at {r['pitch_mm']:g} mm: {r['voxels']} voxels")
    print(f"mesh volume {r['mesh_volume_mm3'] / 1e9:.4f} m3, unit precision {r['unit_precision']:.3f}")
    if r["volume_outside_mm3"] is not None:
        print(
            f"voxel volume outside the mesh {r['volume_outside_mm3'] / 1e6:.2f} L, "
            f"mesh volume missed {r['volume_missed_mm3'] / 1e6:.2f} L"
        )
    for repair in r["repairs"]:
        print(f"repair: {repair}")
    print(f"{r['components']} part(s)")
    for part in r["floating"]:
        cells = f"cells {part['min_cell']}..{part['max_cell']}"
        print(f"warning: floating part of {part['voxels']} voxels at {part['centre_mm']} mm ({cells})")
    counts = ", ".join(f"{n} x {t}" for t, n in r["blocks"].items())
    print(f"{r['pattern']}: {r['block_count']} blocks ({counts}), precision {r['precision']:.3f}")
    if r["dropped_voxels"]:
        print(f"dropped {r['dropped_voxels']} voxels the pattern cannot cover")
    print(
        f"interlock {r['interlock']:.2f} (above the floor {r['interlock_above_floor']:.2f}), "
        f"{len(r['overhangs'])} overhang block(s), mass {r['mass_g'] / 1000:.2f} kg"
    )
    for o in r["overhangs"][:10]:
        print(f"overhang: block {o['id']} ({o['type']}) at cell {o['origin']}")
    print(f"{r['seconds']:.2f} s")
