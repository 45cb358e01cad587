"""The client: one gRPC channel to a hopper-server with the client token (docs/python.md)."""

from __future__ import annotations

import os
import time
import uuid
from typing import Any, Iterator, Mapping, Optional, Union

import grpc
import pandas
from google.protobuf import json_format

from google.protobuf.descriptor import FieldDescriptor
from hopper.v1 import scene_pb2, service_pb2, service_pb2_grpc
from hopper_client._sweep_file import read_sweep_file, sweep_spec


class HopperError(Exception):
    """A call the server refused or could not answer: `code` is the grpc.StatusCode, `details`
    the server's message (it names the field, the value and the allowed range)."""

    def __init__(self, call: str, code: grpc.StatusCode, details: str):
        super().__init__(f"{call}: {code.name}: {details}")
        self.call = call
        self.code = code
        self.details = details


def _read_token(path: str) -> str:
    """The token of a token file: TOKEN or ROLE TOKEN on its first line that is not a comment."""
    with open(path, encoding="utf-8") as file:
        for line in file:
            words = line.split()
            if not words or words[0].startswith("#"):
                continue
            if len(words) > 2:
                raise ValueError(f"{path}: expected TOKEN or ROLE TOKEN, got three words")
            return words[-1]
    raise ValueError(f"{path} holds no token")


def _as_dict(message) -> dict:
    return json_format.MessageToDict(message, preserving_proto_field_name=True,
                                     including_default_value_fields=True)


def _whole_number_keys(descriptor=scene_pb2.Scene.DESCRIPTOR, prefix: str = "") -> frozenset:
    """The scene keys whose proto field is an integer (a count, a seed): the wire carries every
    axis value as a double, and these are given back as ints, as `hopper results` writes them."""
    keys = set()
    for field in descriptor.fields:
        if field.type == FieldDescriptor.TYPE_MESSAGE:
            keys |= _whole_number_keys(field.message_type, prefix + field.name + ".")
        elif field.cpp_type in (FieldDescriptor.CPPTYPE_INT64, FieldDescriptor.CPPTYPE_INT32,
                                FieldDescriptor.CPPTYPE_UINT64, FieldDescriptor.CPPTYPE_UINT32):
            keys.add(prefix + field.name)
    return frozenset(keys)


_WHOLE_NUMBER_KEYS = _whole_number_keys()


def _parameter_value(key: str, value: float):
    return int(value) if key in _WHOLE_NUMBER_KEYS and value == int(value) else value


_STATE_NAMES = {value: name.lower() for name, value in service_pb2.JobState.items()}
_OUTCOME_NAMES = {value: name.lower() for name, value in service_pb2.ReplicatesOutcome.items()}
# A run's status as text: its name without the enum's prefix, lower case (wire/enum_text.hpp).
_RUN_STATUS_NAMES = {value: name.removeprefix("RUN_STATUS_").lower()
                     for name, value in service_pb2.RunStatus.items()}


class Client:
    """A hopper-server's client side: `Client("127.0.0.1:50051", "client.token")`, or with TLS,
    `tls_ca="ca.pem"` (the CA certificate that signed the server's)."""

    def __init__(self, server: str, token_file: str, tls_ca: Optional[str] = None,
                 timeout_s: float = 30):
        self._metadata = (("authorization", "Bearer " + _read_token(token_file)),)
        options = [("grpc.max_receive_message_length", 64 << 20),
                   ("grpc.initial_reconnect_backoff_ms", 200),
                   ("grpc.max_reconnect_backoff_ms", 2000)]
        if tls_ca:
            with open(tls_ca, "rb") as file:
                credentials = grpc.ssl_channel_credentials(root_certificates=file.read())
            self._channel = grpc.secure_channel(server, credentials, options)
        else:
            self._channel = grpc.insecure_channel(server, options)
        self._stub = service_pb2_grpc.HopperServiceStub(self._channel)
        self._timeout_s = timeout_s

    def close(self) -> None:
        self._channel.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exception) -> None:
        self.close()

    def _call(self, name: str, request):
        try:
            return getattr(self._stub, name)(request, metadata=self._metadata,
                                             timeout=self._timeout_s)
        except grpc.RpcError as error:
            raise HopperError(name, error.code(), error.details()) from None

    def submit(self, sweep: Union[str, os.PathLike, Mapping[str, Any]], force: bool = False,
               request_id: Optional[str] = None) -> int:
        """Submits a sweep file's path, or a sweep as a mapping with a sweep file's keys; returns
        the sweep id. Retried while the server is unavailable, under one request id, so that a
        retry never submits twice."""
        spec = (sweep_spec(sweep) if isinstance(sweep, Mapping) else read_sweep_file(os.fspath(sweep)))
        request = service_pb2.SubmitSweepRequest(request_id=request_id or uuid.uuid4().hex,
                                                 sweep=spec, force=force)
        for attempt in range(5):
            try:
                return self._call("SubmitSweep", request).sweep_id
            except HopperError as error:
                if error.code != grpc.StatusCode.UNAVAILABLE or attempt == 4:
                    raise
                time.sleep(0.5 * 2 ** attempt)
        raise AssertionError("unreachable")

    def sweep(self, sweep_id: int) -> dict:
        """The sweep: its spec, its counts by state, whether it has finished, and (replicates by
        precision) its points."""
        return _as_dict(self._call("GetSweep", service_pb2.GetSweepRequest(sweep_id=sweep_id)))

    def watch(self, sweep_id: int, after_cursor: int = 0) -> Iterator[service_pb2.Event]:
        """The sweep's events (hopper.v1.Event: a job's transition, a progress sample, a
        point's judgement, or a checkpoint stored, resumed from or refused), oldest first, then live ones, until the sweep has finished. A lost
        connection is resumed from the last event seen, for up to five minutes."""
        cursor = after_cursor
        failing_since = None
        while True:
            request = service_pb2.WatchSweepRequest(sweep_id=sweep_id, after_cursor=cursor)
            try:
                for event in self._stub.WatchSweep(request, metadata=self._metadata):
                    cursor = event.cursor
                    failing_since = None
                    yield event
                return
            except grpc.RpcError as error:
                retry = error.code() in (grpc.StatusCode.UNAVAILABLE,
                                         grpc.StatusCode.DEADLINE_EXCEEDED)
                failing_since = failing_since or time.monotonic()
                if not retry or time.monotonic() - failing_since > 300:
                    raise HopperError("WatchSweep", error.code(), error.details()) from None
                time.sleep(1)

    def wait(self, sweep_id: int) -> dict:
        """Follows the sweep until it has finished; returns it as sweep() does."""
        for _ in self.watch(sweep_id):
            pass
        return self.sweep(sweep_id)

    def results(self, sweep_id: int) -> pandas.DataFrame:
        """One row per job, the columns of `hopper results --format json`: job_id, index, the
        varied parameters, state, status, discharge_rate_kg_s, its standard error,
        bulk_density_kg_m3, discharged_fraction, bond_number, wall_s, attempts, from_cache, scene_hash, error, and for
        replicates by precision the point's outcome and relative half-width. A value the run does
        not have is NaN (or None)."""
        response = self._call("GetResults", service_pb2.GetResultsRequest(sweep_id=sweep_id))
        points = {self._point_key(p.parameters): p for p in response.replicate_points}
        rows = []
        for entry in response.results:
            job, summary, has = entry.job, entry.result.summary, entry.HasField("result")
            row = {"job_id": job.job_id, "index": job.index}
            row.update({p.key: _parameter_value(p.key, p.value) for p in job.parameters})
            row.update({
                "state": _STATE_NAMES[job.state],
                "status": _RUN_STATUS_NAMES.get(summary.status, "unknown") if has else None,
                "discharge_rate_kg_s":
                    summary.discharge_rate_kg_s if has and summary.HasField("discharge_rate_kg_s")
                    else float("nan"),
                "discharge_rate_standard_error_kg_s":
                    summary.discharge_rate_standard_error_kg_s
                    if has and summary.HasField("discharge_rate_standard_error_kg_s")
                    else float("nan"),
                "bulk_density_kg_m3":
                    summary.bulk_density_kg_m3 if has and summary.bulk_density_kg_m3 > 0
                    else float("nan"),
                "discharged_fraction":
                    summary.discharged_mass_kg / summary.filled_mass_kg
                    if has and summary.filled_mass_kg > 0 else float("nan"),
                "bond_number":
                    job.values.bond_number if job.HasField("values") else float("nan"),
                "wall_s": summary.wall_s if has else float("nan"),
                "attempts": job.attempts,
                "from_cache": job.from_cache,
                "scene_hash": job.scene_hash,
                "error": job.last_error,
            })
            if points:
                point = points.get(self._point_key(job.parameters))
                row["replicates"] = _OUTCOME_NAMES[point.outcome] if point else None
                row["replicates_relative_ci95"] = (
                    point.relative_ci95 if point and point.HasField("relative_ci95")
                    else float("nan"))
            rows.append(row)
        return pandas.DataFrame(rows)

    @staticmethod
    def _point_key(parameters) -> tuple:
        return tuple((p.key, p.value) for p in parameters if p.key != "seed")

    def curves(self, job_id: int) -> pandas.DataFrame:
        """The job's discharge curve M(t): time_s (since the gate opened), discharged_mass_kg,
        particles_left and bridges, at the scene's sample interval. Empty until it succeeded."""
        entry = self._call("GetJob", service_pb2.GetJobRequest(job_id=job_id))
        return pandas.DataFrame(
            [{"time_s": p.time_s, "discharged_mass_kg": p.discharged_mass_kg,
              "particles_left": p.particles_left, "bridges": p.bridges}
             for p in entry.result.summary.curve],
            columns=["time_s", "discharged_mass_kg", "particles_left", "bridges"])

    def job(self, job_id: int) -> dict:
        """One job with its result (once it succeeded) and its scene."""
        return _as_dict(self._call("GetJob", service_pb2.GetJobRequest(job_id=job_id)))

    def fit(self, sweep_id: int, form: Optional[str] = None,
            angle_threshold: Optional[float] = None, include_jammed: bool = False) -> dict:
        """The sweep's fits (hopper.v1.SweepFit as a dictionary): the Beverloo fits per series, C
        against Bo with its forms and AICs, the critical angles. `form`: linear, exponential,
        power_law, or None for the least AIC."""
        request = service_pb2.GetFitRequest(sweep_id=sweep_id, form=form or "",
                                            include_jammed=include_jammed)
        if angle_threshold is not None:
            request.angle_threshold_fraction = angle_threshold
        return _as_dict(self._call("GetFit", request))

    def cancel(self, sweep_id: Optional[int] = None, job_id: Optional[int] = None) -> dict:
        """Cancels a sweep or one job: queued (and held) jobs at once, running ones at their
        next heartbeat. Returns the sweep or the job."""
        if (sweep_id is None) == (job_id is None):
            raise ValueError("cancel: give sweep_id or job_id")
        if sweep_id is not None:
            return _as_dict(self._call("CancelSweep",
                                       service_pb2.CancelSweepRequest(sweep_id=sweep_id)))
        return _as_dict(self._call("CancelJob", service_pb2.CancelJobRequest(job_id=job_id)))
