"""Typed exceptions of the ShakeLab client.

Every error the server answers is RFC 7807 ``application/problem+json``; the client turns it into a
:class:`ProblemError` subclass chosen by HTTP status, carrying the problem's fields.
"""

from __future__ import annotations

from typing import Any


class ShakeLabError(Exception):
    """Base class of everything this package raises on purpose."""


class TransportError(ShakeLabError):
    """The server could not be reached, or did not answer within the timeout."""


class WaitTimeout(ShakeLabError, TimeoutError):
    """:meth:`shakelab.Client.wait` gave up before the job reached a final status."""

    def __init__(self, message: str, last: Any = None):
        super().__init__(message)
        self.last = last  #: the last state of the job seen before giving up


class ProblemError(ShakeLabError):
    """An HTTP error answer of the server (problem+json, or a plain body turned into one).

    Attributes: ``status`` (HTTP status), ``type`` (problem type URI), ``title``, ``detail``,
    ``instance``, ``errors`` (list of ``{"field": JSON pointer, "message": ...}``) and ``body``
    (the whole decoded problem).
    """

    def __init__(self, status: int, problem: dict | None = None, *, method: str = "", url: str = ""):
        problem = dict(problem or {})
        self.status = int(status)
        self.type = problem.get("type", "about:blank")
        self.title = problem.get("title", "")
        self.detail = problem.get("detail", "")
        self.instance = problem.get("instance", "")
        self.errors = list(problem.get("errors") or [])
        self.body = problem
        self.method = method
        self.url = url
        super().__init__(self._message())

    @property
    def slug(self) -> str:
        """Last path segment of ``type``, e.g. ``"validation"``."""
        return str(self.type).rstrip("/").rsplit("/", 1)[-1]

    def _message(self) -> str:
        head = f"{self.status} {self.title or self.slug}".strip()
        if self.detail:
            head += f": {self.detail}"
        for e in self.errors:
            if isinstance(e, dict):
                head += f"\n  {e.get('field', '?')}: {e.get('message', '')}"
        if self.method or self.url:
            head += f"\n  ({self.method} {self.url})"
        return head


class BadRequest(ProblemError):
    """400: malformed JSON or a bad query parameter."""


class Unauthorized(ProblemError):
    """401: missing or invalid token."""


class Forbidden(ProblemError):
    """403: the token's role is insufficient."""


class NotFound(ProblemError):
    """404: no such resource (or route)."""


class MethodNotAllowed(ProblemError):
    """405."""


class Conflict(ProblemError):
    """409: table busy, in fault, no approved identification, resource in use, ..."""


class PayloadTooLarge(ProblemError):
    """413."""


class UnsupportedMediaType(ProblemError):
    """415."""


class ValidationError(ProblemError):
    """422: a well-formed but invalid request; ``errors`` names the fields."""


class ServerError(ProblemError):
    """5xx."""


_BY_STATUS = {
    400: BadRequest,
    401: Unauthorized,
    403: Forbidden,
    404: NotFound,
    405: MethodNotAllowed,
    409: Conflict,
    413: PayloadTooLarge,
    415: UnsupportedMediaType,
    422: ValidationError,
}


def problem_error(status: int, problem: dict | None, *, method: str = "", url: str = "") -> ProblemError:
    """The :class:`ProblemError` subclass for ``status``, built from a decoded problem body."""
    cls = _BY_STATUS.get(status, ServerError if status >= 500 else ProblemError)
    return cls(status, problem, method=method, url=url)
