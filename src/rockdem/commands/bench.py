"""``rockdem bench``: the engine throughput benchmark (and, later, end-to-end timings)."""

import typer

from .common import emit_json


def register(app):
    @app.command()
    def bench(
        json_out: bool = typer.Option(False, "--json", help="JSON lines only."),
        steps: int = typer.Option(2000, help="Timed steps per repeat."),
        threads: str = typer.Option("1,2", help="Comma-separated Numba thread counts."),
    ):
        """Engine throughput on a bonded ~11,600-disk specimen between platens."""
        from ..bench import engine_benchmark

        for row in engine_benchmark(tuple(int(t) for t in threads.split(",")), steps):
            if json_out:
                emit_json(row)
            else:
                typer.echo(
                    f"threads={row['threads']} balls={row['balls']} bonds={row['bonds']} steps={row['steps']} "
                    f"seconds={row['seconds']} ball_steps_per_s={row['ball_steps_per_s']:.3g}"
                )
