"""hopper's Python client: submit sweeps to a hopper-server, watch them, and read their results,
discharge curves and fits as pandas DataFrames and dictionaries (docs/python.md).

The gRPC stubs are generated at build time into BUILD/python; put that folder and this package's
folder (python/) on PYTHONPATH.
"""

from hopper_client._client import Client, HopperError
from hopper_client._sweep_file import SweepFileError, read_sweep_file, sweep_spec

__all__ = ["Client", "HopperError", "SweepFileError", "read_sweep_file", "sweep_spec"]
