"""hopper_client against a real server and worker: submit, watch, results, curves, fit, cancel,
and the errors a user meets, as Python exceptions carrying the gRPC status."""

import math

import grpc
import pandas
import pytest

from conftest import TINY_SCENE
from hopper_client import HopperError, SweepFileError, read_sweep_file


def test_a_sweep_runs_and_its_results_curves_and_fit_come_back_as_data(service):
    service.start_worker()
    with service.client() as client:
        sweep_id = client.submit({
            "name": "python",
            "scene": TINY_SCENE,
            "axes": {"hopper.outlet_width_m": [0.008, 0.01, 0.012], "seed": [1, 2]},
        })
        events = list(client.watch(sweep_id))
        transitions = [e for e in events if e.HasField("transition")]
        # Every job is submitted, leased and ends: three transitions each, at least.
        assert len(transitions) >= 3 * 6
        assert client.sweep(sweep_id)["finished"] is True

        results = client.results(sweep_id)
        assert isinstance(results, pandas.DataFrame)
        assert len(results) == 6
        assert list(results["state"]) == ["succeeded"] * 6
        assert set(results["hopper.outlet_width_m"]) == {0.008, 0.01, 0.012}
        assert set(results["seed"]) == {1, 2}
        assert all(isinstance(seed, int) for seed in results["seed"].tolist())  # not 1.0
        assert (results["discharge_rate_kg_s"] > 0).all()
        assert "replicates" not in results.columns

        job_id = int(results["job_id"][0])
        curve = client.curves(job_id)
        # The scene ends at a discharged fraction; the last sample of the curve says the same.
        filled = client.job(job_id)["result"]["summary"]["filled_mass_kg"]
        assert results["discharged_fraction"][0] == curve["discharged_mass_kg"].iloc[-1] / filled
        assert list(curve.columns) == ["time_s", "discharged_mass_kg", "particles_left", "bridges"]
        assert len(curve) > 2
        assert curve["discharged_mass_kg"].is_monotonic_increasing
        assert curve["particles_left"].is_monotonic_decreasing
        job = client.job(job_id)
        assert job["job"]["job_id"] == str(job_id)  # int64 travels as a JSON string
        assert job["result"]["summary"]["status"] == "RUN_STATUS_COMPLETED"  # the enum's name
        assert set(results["status"]) == {"completed"}

        fit = client.fit(sweep_id)
        assert fit["runs"] == 6
        assert len(fit["beverloo"]) == 1
        assert [p["replicates"] for p in fit["beverloo"][0]["points"]] == [2, 2, 2]


def test_replicates_by_precision_and_a_choice_axis_by_name_from_a_sweep_file(service, tmp_path):
    service.start_worker()
    scene = "\n".join([
        "particles: {count: 120, diameter_m: 0.002, density_kg_m3: 2500}",
        "material: {youngs_modulus_pa: 5.0e+7}",
        "hopper: {bin_width_m: 0.02, bin_height_m: 0.06, outlet_width_m: 0.01, half_angle_deg: 90,"
        " thickness_m: 0.005}",
        "fill: {max_settle_time_s: 0.5}",
        "discharge: {end_mass_fraction: 0.6}", ""])
    (tmp_path / "tiny.yaml").write_text(scene)
    (tmp_path / "r.sweep.yaml").write_text(
        "name: r\nscene: tiny.yaml\nseeds: {until_relative_ci: 0.000001, min: 2, max: 3}\n"
        "axes:\n  hopper.thickness_boundary: [periodic, walls]\n")
    spec = read_sweep_file(str(tmp_path / "r.sweep.yaml"))
    assert list(spec.axes[0].names) == ["periodic", "walls"]
    with service.client() as client:
        sweep_id = client.submit(tmp_path / "r.sweep.yaml")
        decisions = [e.replicates for e in client.watch(sweep_id) if e.HasField("replicates")]
        assert decisions, "no point was judged"
        sweep = client.sweep(sweep_id)
        assert [p["outcome"] for p in sweep["replicate_points"]] == ["MAX_REACHED"] * 2
        results = client.results(sweep_id)
        assert len(results) == 6
        assert list(results["hopper.thickness_boundary"]) == [0, 1] * 3
        assert set(results["replicates"]) == {"max_reached"}
        assert (results["replicates_relative_ci95"] > 0.000001).all()


def test_refusals_are_exceptions_with_the_status_and_the_servers_message(service, tmp_path):
    with service.client() as client:
        with pytest.raises(HopperError) as refused:
            client.submit({"scene": TINY_SCENE, "axes": {"hopper.outlet_width_m": [0.001]}})
        assert refused.value.code == grpc.StatusCode.INVALID_ARGUMENT
        assert "hopper.outlet_width_m" in refused.value.details
        assert "0.001 m is not wider than the largest particle diameter" in refused.value.details

        with pytest.raises(HopperError) as missing:
            client.sweep(999)
        assert missing.value.code == grpc.StatusCode.NOT_FOUND

        with pytest.raises(SweepFileError, match="particles.colour: unknown scene key"):
            client.submit({"scene": dict(TINY_SCENE, particles={"colour": 1})})

    (tmp_path / "wrong.token").write_text("not-a-token\n")
    (tmp_path / "wrong.token").chmod(0o600)
    with service.client(tmp_path / "wrong.token") as stranger:
        with pytest.raises(HopperError) as unauthenticated:
            stranger.sweep(1)
        assert unauthenticated.value.code == grpc.StatusCode.UNAUTHENTICATED


def test_cancel_ends_queued_jobs_at_once(service):
    with service.client() as client:  # no worker: the jobs stay queued
        sweep_id = client.submit({"scene": TINY_SCENE, "axes": {"seed": [1, 2, 3]}})
        cancelled = client.cancel(sweep_id=sweep_id)
        assert cancelled["finished"] is True
        assert set(client.results(sweep_id)["state"]) == {"cancelled"}
        assert math.isnan(client.results(sweep_id)["discharge_rate_kg_s"][0])
        with pytest.raises(ValueError):
            client.cancel()
