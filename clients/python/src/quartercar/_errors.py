"""Exceptions raised by the client."""

from __future__ import annotations

from typing import Any, Dict, List, Optional


class QuartercarError(Exception):
    """Base class of every error this package raises on purpose."""


class ProblemError(QuartercarError):
    """The server refused a request and explained why in a problem document.

    The server answers every error as ``application/problem+json`` with a stable
    ``code`` (``invalid_parameters``, ``unauthenticated``, ``not_found`` ...). The whole
    document is kept in :attr:`problem`; the usual members are also attributes.

    Attributes:
        status: HTTP status code (e.g. 422).
        code: the server's stable error code, or ``None`` when the answer was not a
            problem document (a proxy's error page, say).
        title: short human-readable summary.
        detail: what exactly was wrong.
        pointer: JSON pointer of the offending body field (``/params/m_s``), if any.
        parameter: name of the offending query parameter, if any.
        line: line of an uploaded Tracker file the problem is on, if any.
        column: column of that line, if any.
        errors: every individual complaint (each a dict with ``pointer`` and ``detail``).
        retry_after: seconds the server asked to wait (``Retry-After``), if it did.
        problem: the whole problem document as a dict.
    """

    def __init__(
        self,
        status: int,
        problem: Dict[str, Any],
        retry_after: Optional[float] = None,
        method: Optional[str] = None,
        url: Optional[str] = None,
    ) -> None:
        self.status: int = int(problem.get("status", status) or status)
        self.problem: Dict[str, Any] = problem
        self.code: Optional[str] = problem.get("code")
        self.title: Optional[str] = problem.get("title")
        self.detail: Optional[str] = problem.get("detail")
        self.pointer: Optional[str] = problem.get("pointer")
        self.parameter: Optional[str] = problem.get("parameter")
        self.line: Optional[int] = problem.get("line")
        self.column: Optional[int] = problem.get("column")
        self.errors: List[Dict[str, Any]] = list(problem.get("errors") or [])
        self.retry_after: Optional[float] = retry_after
        self.method = method
        self.url = url
        super().__init__(self._message())

    def _message(self) -> str:
        head = f"{self.status}"
        if self.code:
            head += f" {self.code}"
        text = self.detail or self.title or "request failed"
        where = []
        if self.pointer:
            where.append(f"at {self.pointer}")
        if self.parameter:
            where.append(f"parameter {self.parameter}")
        if self.line is not None:
            where.append(f"line {self.line}" + (f", column {self.column}" if self.column is not None else ""))
        tail = f" ({'; '.join(where)})" if where else ""
        request = f" [{self.method} {self.url}]" if self.method and self.url else ""
        return f"{head}: {text}{tail}{request}"


class JobError(QuartercarError):
    """A simulation, fit or sweep job ended without succeeding (failed or cancelled).

    Attributes:
        job: the last state the server reported (a run, fit or sweep document).
        status: the job's final status (``failed`` or ``cancelled``).
    """

    def __init__(self, job: Dict[str, Any]) -> None:
        self.job = job
        self.status: str = str(job.get("status"))
        reason = job.get("error") or "no reason given"
        super().__init__(f"{job.get('kind', 'job')} {job.get('id')} {self.status}: {reason}")


class JobTimeout(QuartercarError, TimeoutError):
    """A job was still queued or running when the time allowed to wait for it ran out.

    Attributes:
        job: the last state the server reported; poll it again later by its ``id``.
    """

    def __init__(self, job: Dict[str, Any], waited_s: float) -> None:
        self.job = job
        self.waited_s = waited_s
        super().__init__(
            f"{job.get('kind', 'job')} {job.get('id')} still {job.get('status')} after {waited_s:.1f} s"
        )
