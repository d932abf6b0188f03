"""ShakeLab Python client: REST API v1, live telemetry, reports and UFF export.

    from shakelab import Client
    c = Client("http://127.0.0.1:8080")          # token: argument, SHAKELAB_TOKEN, token file
    spec = c.create_spec({...})
    run = c.wait(c.start_run(spec.id), timeout_s=600)
    sig = c.run_signals(run.id)                   # numpy arrays: sig["a"], sig["aref"], sig.t
"""

from .client import DEFAULT_SIGNALS, Client, resolve_token
from .errors import (BadRequest, Conflict, Forbidden, MethodNotAllowed, NotFound, PayloadTooLarge,
                     ProblemError, ServerError, ShakeLabError, TransportError, Unauthorized,
                     UnsupportedMediaType, ValidationError, WaitTimeout)
from .types import Frf, Identification, Resource, Run, Signals, Spec

__version__ = "0.1.0"
__all__ = [
    "Client", "resolve_token", "DEFAULT_SIGNALS", "ShakeLabError", "ProblemError", "TransportError",
    "WaitTimeout", "BadRequest", "Unauthorized", "Forbidden", "NotFound", "MethodNotAllowed",
    "Conflict", "PayloadTooLarge", "UnsupportedMediaType", "ValidationError", "ServerError",
    "Resource", "Spec", "Identification", "Run", "Signals", "Frf",
]
