"""The benchmark's figures on a tiny run (their keys, never their speed), the numba cache
reused by the next process, and the averaged model without resistance against eqs. 11-13
integrated by solve_ivp."""

import pytest

from vfm_drake.experiments.benchmark import format_benchmark, run_benchmark, sil_url
from vfm_drake.experiments.first_use import compile_times
from vfm_drake.hardware.lcm_url import check_lcm_url

KERNELS = {"compiled", "python"}


def test_a_tiny_run_has_every_figure():
    out = run_benchmark(cycle_seconds=0.05, averaged_seconds=0.5, repeats=1,
                        open_loop_repeats=3, closed_loop_repeats=3, closed_loop_timeout_s=0.3,
                        trials=2, workers=1,
                        campaigns=(("averaged", "compiled"),), compile_time=False,
                        sil_seconds=0.2, sil_renderers=("sprite",))
    assert set(out) == {"machine", "targets", "compile", "open_loop", "closed_loop",
                        "campaign", "peer", "sil"}
    assert {"processor", "cpus", "python", "drake", "numba", "scipy", "load_average",
            "load_average_after"} <= set(out["machine"])
    for fidelity in ("cycle", "averaged"):
        open_loop = out["open_loop"][fidelity]
        assert set(open_loop) == KERNELS | {"sim_seconds", "ratio", "median", "samples"}
        for kernels in KERNELS:  # the best of the three runs and their median
            assert len(open_loop["samples"][kernels]) == 3
            assert open_loop[kernels] == max(open_loop["samples"][kernels])
            assert open_loop["median"][kernels] == sorted(open_loop["samples"][kernels])[1]
        closed = out["closed_loop"][fidelity]
        assert set(closed) == KERNELS | {"ratio", "median", "samples"}
        for kernels in KERNELS:  # the fastest of the three runs kept whole, and the median
            assert closed[kernels]["realtime_factor"] == max(closed["samples"][kernels])
            assert closed["median"][kernels] == sorted(closed["samples"][kernels])[1]
        # The kernels do not change the trial's result.
        assert closed["compiled"]["position_error_mm"] == closed["python"]["position_error_mm"]
    assert out["campaign"]["cycle"] == {"compiled": None, "python": None}
    campaign = out["campaign"]["averaged"]["compiled"]
    assert campaign["success_rate"] == 1.0 and campaign["wall_seconds"] > 0
    assert {"solve_ivp_realtime_factor", "solve_ivp_rhs_evaluations",
            "averaged_none_compiled_realtime_factor", "averaged_none_python_realtime_factor",
            "max_difference_mm", "drift_mm", "sim_seconds"} == set(out["peer"])
    assert set(out["sil"]) == {"sprite"}
    assert set(out["sil"]["sprite"]) == {"real_time_factor", "status_rate_hz",
                                         "camera_rate_hz", "cpu_seconds_per_sim_second",
                                         "start_cpu_seconds"}
    text = format_benchmark(out)
    assert "campaign, averaged, compiled: 2 trials" in text and "sil, sprite camera" in text
    assert "open loop, averaged, the median of 3 runs" in text


def test_the_averaged_model_without_resistance_integrates_eqs_11_to_13():
    """The drift from rest at O until the drive stops, by the station (1 ms symplectic
    Euler) and by solve_ivp: within 0.1 mm over about 40 mm."""
    peer = run_benchmark(repeats=1, closed_loop=False, trials=0, compile_time=False,
                         cycle_seconds=0.01, averaged_seconds=0.1, sil_seconds=0)["peer"]
    assert peer["drift_mm"] > 30.0
    assert peer["max_difference_mm"] < 0.1


def test_the_numba_cache_is_reused_by_the_next_process():
    """The station's block loop, the camera frame's, the pose filter's and the supervisor's
    kernels alike: compiled in the first fresh process, loaded from the cache in the next,
    where loading is faster than compiling."""
    pytest.importorskip("numba")
    times = compile_times(("averaged",))
    assert times["from_cache"] is True
    assert set(times["cold_seconds"]) == {"averaged", "camera frame", "pose filter",
                                          "supervisor"}
    for part, cold in times["cold_seconds"].items():
        assert times["warm_seconds"][part] < cold


def test_the_sil_benchmark_listens_on_a_port_of_its_own():
    """Two benchmarks at once (two processes) do not count each other's SIL messages, nor
    those of a SIL on the default port 7667: each has its own valid, host-only URL."""
    urls = [sil_url(pid) for pid in (1, 2, 4242, 123_456)]
    assert len(set(urls)) == len(urls)
    for url in urls:
        check_lcm_url(url)
        assert url.endswith("?ttl=0") and ":7667?" not in url
