"""Model update benchmark: ``python benchmarks/bench_model.py`` (also ``flexair bench model``)."""

from flexair.bench.model import format_model_benchmark, run_model_benchmark

if __name__ == "__main__":
    for robot in ("loop-link", "serial-link"):
        print(format_model_benchmark(run_model_benchmark(robot)))
