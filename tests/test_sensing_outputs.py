"""A run with sensors and an estimator reports the estimate against the truth: metrics.json has
the estimate error and the slip detections (with what the slip codes mean), and the MCAP log has
the estimate, its covariance and the slip flag (issue 27 item 9)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import omnikin
from omnikin.cli import main

EKF = omnikin.data.example_path("scenarios") / "four_mecanum_ekf_slip.yaml"


def test_metrics_json_has_estimate_error_and_slip(tmp_path):
    assert main(["simulate", str(EKF), "--out", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / f"{EKF.stem}.metrics.json").read_text())
    run = omnikin.load_scenario(EKF).run()
    d = run.estimate - run.pose
    pos = np.hypot(d[:, 0], d[:, 1])
    err = doc["sensing"]["estimate_error"]
    assert err["rms_position"] == pytest.approx(float(np.sqrt(np.mean(pos**2))), rel=1e-12)
    assert err["final_position"] == pytest.approx(float(pos[-1]), rel=1e-12)
    slip = doc["sensing"]["slip"]
    assert slip["flagged_steps"] == int(np.count_nonzero(run.slip)) > 0
    assert slip["first_time"] == pytest.approx(float(run.t[np.nonzero(run.slip)[0][0]]))
    assert "i >= 1: wheel i" in slip["codes"]


def test_a_run_without_an_estimator_has_no_sensing_block(tmp_path):
    fig08 = omnikin.data.example_path("scenarios") / "fig08_four_mecanum_static_pi.yaml"
    assert main(["simulate", str(fig08), "--out", str(tmp_path)]) == 0
    assert "sensing" not in json.loads((tmp_path / f"{fig08.stem}.metrics.json").read_text())


def test_mcap_has_the_estimate_its_covariance_and_slip(tmp_path):
    pytest.importorskip("mcap")
    from mcap.reader import make_reader

    log = tmp_path / "run.mcap"
    assert main(["simulate", str(EKF), "--out", str(tmp_path), "--log", str(log)]) == 0
    run = omnikin.load_scenario(EKF).run()
    with open(log, "rb") as fh:
        reader = make_reader(fh)
        topics = {c.topic for c in reader.get_summary().channels.values()}
        assert "/omnikin/estimate" in topics
        msgs = [
            json.loads(m.data) for _, _, m in reader.iter_messages(topics=["/omnikin/estimate"])
        ]
    assert len(msgs) == run.t.size
    k = len(msgs) // 2
    assert msgs[k]["x"] == pytest.approx(run.estimate[k, 0], abs=0)
    np.testing.assert_allclose(
        np.reshape(msgs[k]["covariance"], (3, 3)), run.estimate_covariance[k], rtol=1e-15
    )
    assert msgs[k]["std_theta"] == pytest.approx(np.sqrt(run.estimate_covariance[k, 2, 2]))
    assert [m["slip"] for m in msgs] == [int(s) for s in run.slip]
