"""`milabot twin [PLAN]`: serve the digital twin page and the relay to robots (docs/twin.md)."""

from __future__ import annotations

import asyncio
import webbrowser

from ..errors import MilabotError


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "twin",
        help="serve the digital twin web page (plan playback, live mode, editing)",
        description="Serve the digital twin: a Three.js page that plays a plan, mirrors robots live "
        "and edits setups, plus a token-protected WebSocket relay to robots. Prints the page URL "
        "(with its session token).",
    )
    parser.add_argument("plan", nargs="?", help="plan file (protobuf JSON of milabot.v1.Plan) to show")
    parser.add_argument("--port", type=int, default=8765, help="TCP port (default 8765; 0 picks a free one)")
    parser.add_argument(
        "--host", default="127.0.0.1", help="address to bind (default 127.0.0.1: this machine only)"
    )
    parser.add_argument(
        "--robot",
        action="append",
        default=[],
        metavar="URL",
        help="robot (or software robot) WebSocket URL, e.g. ws://10.0.0.7:81/; repeat for several",
    )
    parser.add_argument(
        "--key-file",
        action="append",
        default=[],
        metavar="F",
        help="pre-shared key file for the robots: one for all, or one per --robot in the same order",
    )
    parser.add_argument(
        "--model", metavar="F", help="robot model JSON (default protocol/robot/milabot_robot.json)"
    )
    parser.add_argument("--workdir", default=".", help="folder where the page's 'save setup' writes files")
    parser.add_argument("--open", action="store_true", help="open the page in the default browser")
    parser.set_defaults(func=run)


def robots_from_args(urls: list[str], key_files: list[str]) -> list[tuple[str, bytes]]:
    from ..robot.protocol import load_key

    for url in urls:
        if not url.startswith(("ws://", "wss://")):
            raise MilabotError(f"robot URL {url!r} must start with ws:// or wss://")
    if urls and not key_files:
        raise MilabotError("--robot needs --key-file (the robot's pre-shared key)")
    if key_files and not urls:
        raise MilabotError("--key-file given without --robot")
    if len(key_files) not in (1, len(urls)):
        raise MilabotError(
            f"give one --key-file for all robots or one per robot ({len(urls)}), not {len(key_files)}"
        )
    keys = [load_key(f) for f in key_files]
    return [(url, keys[0] if len(keys) == 1 else keys[n]) for n, url in enumerate(urls)]


def run(args) -> int:
    from ..twin import TwinServer

    if not 0 <= args.port <= 65535:
        raise MilabotError(f"--port {args.port} is not a TCP port")
    server = TwinServer(
        plan_path=args.plan,
        host=args.host,
        port=args.port,
        robots=robots_from_args(args.robot, args.key_file),
        model_path=args.model,
        workdir=args.workdir,
    )

    async def main() -> None:
        await server.start()
        print(f"milabot twin: {server.url}", flush=True)
        if args.host not in ("127.0.0.1", "localhost", "::1"):
            print(f"milabot twin: listening on {args.host}: anyone with the URL can see and drive the robots")
        if args.open:
            webbrowser.open(server.url)
        try:
            await asyncio.Event().wait()
        finally:
            await server.close()

    asyncio.run(main())
    return 0
