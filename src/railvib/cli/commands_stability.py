"""``railvib stability``: eigenvalues against speed, critical hunting speed, root locus."""

from __future__ import annotations

from railvib.cli.common import add_vehicle, print_json, vehicle_from_args


def register(sub) -> None:
    p = sub.add_parser("stability", help="hunting stability of a 3D vehicle: critical speed and root locus")
    add_vehicle(p)
    p.add_argument("--speeds", default="50:600:10", metavar="START:STOP:STEP",
                   help="speeds in km/h, START:STOP:STEP or a comma list (default 50:600:10)")
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    p.add_argument("--plot", metavar="FILE.png", help="save the root locus and the damping against speed")
    p.add_argument("-o", "--out", metavar="FILE.nc", help="save the eigenvalues (NetCDF)")
    p.set_defaults(func=cmd_stability)


def cmd_stability(args) -> int:
    from railvib.analysis.stability import parse_speeds, stability
    from railvib.models.vehicle3d import vehicle3d

    speeds = parse_speeds(args.speeds)
    spec = vehicle_from_args(args)
    result = stability(vehicle3d(spec), speeds)
    if args.out:
        from railvib.io.netcdf import save_dataset

        save_dataset(result.data, args.out)
    if args.plot:
        from railvib.plotting.stability import save_figure

        save_figure(result.plot(), args.plot)
    if args.json:
        print_json(result.to_json())
        return 0
    crit = result.critical_speed_kmh
    print(f"{spec.name}: {len(speeds)} speeds, {speeds[0]:g} to {speeds[-1]:g} km/h")
    if crit is None:
        print(f"stable over the sweep; least damped: {result.mode} {result.hunting_frequency_hz:.3f} Hz, "
              f"zeta {min(result.data['least_damping_ratio'].values):.4f}")
    else:
        print(f"critical speed {crit:.1f} km/h: {result.mode} at {result.hunting_frequency_hz:.3f} Hz")
    return 0
