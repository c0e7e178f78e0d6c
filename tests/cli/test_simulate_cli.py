import json
import subprocess
import sys
import textwrap

import pytest


def test_example_with_plot(cli, tmp_path):
    png = tmp_path / "h.png"
    code, out, _ = cli("simulate", "--example", "head-on", "--plot", str(png))
    assert code == 0
    assert "closest" in out and "between aircraft 0 and 1" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_json_output(cli):
    code, out, _ = cli("simulate", "--example", "crossing", "--json")
    data = json.loads(out)
    assert code == 0
    for key in ["min_separation", "min_separation_time", "pair", "rms_turn_rate", "status"]:
        assert key in data
    assert data["min_separation"] > 2.0 and data["status"] == "ok"


def test_param_override_and_hypotheses(cli):
    code, out, _ = cli("simulate", "--example", "head-on", "--param", "alpha_s=85deg",
                       "--json")  # fmt: skip
    assert code in (0, 1)
    assert json.loads(out)["hypotheses_violated"] == ["fov-wider-than-hemisphere",
                                                       "margin-angle-below-fov"]  # fmt: skip


def test_scenario_file_and_user_controller(cli, tmp_path, monkeypatch):
    (tmp_path / "straight_law.py").write_text(
        textwrap.dedent("""
        import numpy as np
        from fovca_verify import Commands

        def fly_straight(q, theta, dest, params):
            n = len(theta)
            return Commands(np.zeros(n), np.zeros(n), np.full(n, params.v_plus))
    """)
    )
    scenario = tmp_path / "s.json"
    scenario.write_text(json.dumps({
        "q0": [[-10, 0, 0], [10, 0, 0]], "theta0": [0, 3.141592653589793],
        "dest": [[50, 0, 0], [-50, 0, 0]], "steps": 600,
    }))  # fmt: skip
    monkeypatch.chdir(tmp_path)
    code, out, _ = cli("simulate", str(scenario), "--controller",
                       "straight_law:fly_straight", "--json")  # fmt: skip
    data = json.loads(out)
    assert code == 1 and data["collision"] and data["min_separation"] < 2.0
    assert data["controller"] == "straight_law:fly_straight"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["simulate", "--example", "head-on", "--param", "r=0"], "parameter r=0.0: must be > 0"),
        (["simulate", "--example", "head-on", "--param", "rr=1"], "unknown parameter 'rr'"),
        (["simulate", "--example", "head-on", "--param", "dt=nan"], "parameter dt=nan"),
        (["simulate", "--example", "head-on", "--controller", "nope"], "--controller 'nope'"),
        (["simulate", "--example", "head-on", "--controller", "no_such_mod:f"], "cannot import"),
        (["simulate", "--example", "head-on", "--controller", "math:nothing"], "no attribute"),
        (["simulate", "--example", "head-on", "--controller", "math:pi"], "not callable"),
        (["simulate", "/no/such/file.json"], "cannot be read"),
        (["simulate", "--example", "head-on", "--plot", "out.jpg"], "must end in .png"),
        (["simulate", "--example", "head-on", "--plot", "/no/such/dir/x.png"], "cannot be written"),
        (["simulate", "--example", "nowhere"], "invalid choice"),
        (["simulate"], "required"),
        (["fly"], "invalid choice"),
    ],
)
def test_bad_input_one_line_exit_2(cli, argv, message):
    code, _, err = cli(*argv)
    assert code == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1, err


def test_overlapping_start_exit_2(cli, tmp_path):
    path = tmp_path / "overlap.json"
    path.write_text(
        '{"q0": [[0,0,0],[1,0,0]], "theta0": [0,0], "dest": [[9,0,0],[9,1,0]], "steps": 5}'
    )
    code, _, err = cli("simulate", str(path))
    assert code == 2 and "overlap at t=0" in err and len(err.splitlines()) == 1


def test_console_script_end_to_end(tmp_path):
    png = tmp_path / "h.png"
    argv = ["simulate", "--example", "head-on", "--plot", str(png)]
    done = subprocess.run(
        [sys.executable, "-m", "fovca_verify", *argv], capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, done.stderr
    assert png.stat().st_size > 10_000


@pytest.mark.slow
def test_bench_quick_json(cli):
    code, out, _ = cli("bench", "--quick", "--repeats", "1", "--json")
    data = json.loads(out)
    assert code == 0
    assert data["kernel_n2_aircraft_steps_per_s"] > 0
    assert data["kernel_n10_aircraft_steps_per_s"] > 0
    assert data["batched_example_aircraft_steps_per_s"] > 0
    for law in ("trivial", "python_law"):  # engine time per step over the controller's own
        detail = data["engine_overhead_detail"][law]
        ratio = detail["engine_per_step_us"] / detail["controller_us"]
        assert data[f"engine_overhead_{law}"] == pytest.approx(ratio) and ratio > 0
    for name in ("serial", "2_workers", "dask_local_2"):
        assert data[f"campaign_{name}_sims_per_s"] > 0
        assert data["overhead_per_task_ms"][name] >= 0
