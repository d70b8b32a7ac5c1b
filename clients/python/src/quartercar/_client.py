"""The HTTP client of the quartercar results server."""

from __future__ import annotations

import email.utils
import io
import json
import os
import re
import sys
import time
import uuid
from pathlib import Path
from typing import (
    Any,
    Dict,
    Iterable,
    List,
    Mapping,
    Optional,
    Sequence,
    Tuple,
    Union,
)
from urllib.parse import quote

import requests

from . import _optional
from ._errors import JobError, JobTimeout, ProblemError
from ._routes import META_ROUTES, ROUTES, SUBMISSIONS

__all__ = ["Client", "DEFAULT_URL"]

#: Where a server started with ``quartercar serve`` listens unless told otherwise.
DEFAULT_URL = "http://127.0.0.1:8080"

#: The longest ``wait`` the server accepts on the routes that queue a job [s].
SERVER_MAX_WAIT_S = 60.0

_TERMINAL = ("succeeded", "failed", "cancelled")
_HEX_ID = re.compile(r"^[0-9a-f]{32}$")

JSON = Dict[str, Any]
Params = Mapping[str, Any]
QueryValue = Union[str, int, float, bool, None]
Query = List[Tuple[str, str]]


def _text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def _query(pairs: Iterable[Tuple[str, Any]]) -> Query:
    """Query pairs without the unset ones, every value as text (booleans as true/false)."""
    return [(key, _text(value)) for key, value in pairs if value is not None]


def _tag_pairs(tags: Union[None, str, Mapping[str, Any], Iterable[str]]) -> Query:
    """``tag=KEY:VALUE`` pairs from a mapping, one ``KEY:VALUE`` string, or several."""
    if tags is None:
        return []
    if isinstance(tags, str):
        return [("tag", tags)]
    if isinstance(tags, Mapping):
        return [("tag", f"{key}:{value}") for key, value in tags.items()]
    return [("tag", str(tag)) for tag in tags]


def _param_pairs(param: Union[None, str, Mapping[str, Any], Iterable[str]]) -> Query:
    """``param=NAME:MIN:MAX`` pairs; a mapping gives ``name -> (min, max)`` (either None)."""
    if param is None:
        return []
    if isinstance(param, str):
        return [("param", param)]
    if isinstance(param, Mapping):
        out = []
        for name, bounds in param.items():
            lo, hi = bounds
            out.append(("param", f"{name}:{'' if lo is None else lo}:{'' if hi is None else hi}"))
        return out
    return [("param", str(p)) for p in param]


def _backoff(attempt: int) -> float:
    """Seconds to wait before retry ``attempt + 1`` when the server named no time."""
    return min(0.5 * 2**attempt, 8.0)


def _retry_after(response: requests.Response) -> Optional[float]:
    """The ``Retry-After`` header in seconds (delta-seconds or an HTTP date), if any."""
    value = response.headers.get("Retry-After")
    if value is None:
        return None
    value = value.strip()
    try:
        return max(0.0, float(value))
    except ValueError:
        pass
    try:
        when = email.utils.parsedate_to_datetime(value)
    except (TypeError, ValueError):
        return None
    if when is None:
        return None
    return max(0.0, when.timestamp() - time.time())


def _drop_none(body: Mapping[str, Any]) -> JSON:
    return {key: value for key, value in body.items() if value is not None}


class Client:
    """A connection to one quartercar server.

    Every quantity is SI, as on the server: lengths in m, times in s, masses in kg,
    stiffnesses in N/m, dampings in N·s/m, forces in N, frequencies in Hz. Displacements
    are deviations from static equilibrium, positive up.

    Args:
        url: the server's address, e.g. ``http://127.0.0.1:8080``.
        token: an API token (``qc_...``); sent as ``Authorization: Bearer <token>``. A
            personal database (no accounts) needs none; a class server does.
        timeout: seconds to wait for the server's answer to each request (on calls that
            ask the server to wait for a job, that wait is added).
        retries: how many times a request answered 429 (too many requests) or 503
            (unavailable) is sent again, after the ``Retry-After`` the server asked for;
            a submission (a simulation, fit or sweep) is sent again as well when its
            connection failed, under the same ``Idempotency-Key``.
        max_retry_wait: the longest ``Retry-After`` [s] the client sleeps through; a longer
            one raises the :class:`ProblemError` at once (its ``retry_after`` tells when to
            come back).
        session: a ``requests.Session`` to use (one is made otherwise).

    Errors of the server raise :class:`quartercar.ProblemError`.
    """

    def __init__(
        self,
        url: str = DEFAULT_URL,
        token: Optional[str] = None,
        timeout: float = 30.0,
        retries: int = 3,
        *,
        max_retry_wait: float = 60.0,
        session: Optional[requests.Session] = None,
    ) -> None:
        self.url = url.rstrip("/")
        self.token = token or None
        self.timeout = float(timeout)
        self.retries = max(0, int(retries))
        self.max_retry_wait = float(max_retry_wait)
        self._http = session or requests.Session()
        self._http.headers.setdefault("User-Agent", "quartercar-python/0.1")
        self._courses: Optional[List[JSON]] = None

    @classmethod
    def from_env(cls, **kwargs: Any) -> "Client":
        """A client for ``QUARTERCAR_URL`` (default ``http://127.0.0.1:8080``) with the
        token in ``QUARTERCAR_TOKEN`` (none when unset). Keyword arguments go to
        :class:`Client` (``timeout``, ``retries`` ...)."""
        url = os.environ.get("QUARTERCAR_URL") or DEFAULT_URL
        token = os.environ.get("QUARTERCAR_TOKEN") or None
        kwargs.setdefault("token", token)
        return cls(url, **kwargs)

    def __repr__(self) -> str:
        return f"Client({self.url!r}, token={'set' if self.token else None})"

    def close(self) -> None:
        """Closes the connections kept open."""
        self._http.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    # ------------------------------------------------------------------ transport

    def _url(self, route: str, path: Optional[Mapping[str, str]] = None) -> Tuple[str, str]:
        method, template = ROUTES[route] if route in ROUTES else META_ROUTES[route]
        filled = template
        for key, value in (path or {}).items():
            filled = filled.replace("{" + key + "}", quote(str(value), safe=""))
        if "{" in filled:
            raise ValueError(f"route {route} needs {template}")
        return method, self.url + filled

    def _request(
        self,
        route: str,
        *,
        path: Optional[Mapping[str, str]] = None,
        query: Optional[Query] = None,
        body: Any = None,
        data: Optional[bytes] = None,
        content_type: Optional[str] = None,
        extra_wait: float = 0.0,
        accept: Optional[str] = None,
    ) -> requests.Response:
        """Sends one request of the route table, retrying 429 and 503 as configured.

        A submission or upload (a route of ``SUBMISSIONS``) carries an ``Idempotency-Key``,
        the same on each retry, and is retried as well when its connection failed or timed
        out: the server answers a repetition with the job the first attempt queued, or the
        run it stored, if it did.
        """
        method, url = self._url(route, path)
        headers: Dict[str, str] = {}
        if route in SUBMISSIONS:
            headers["Idempotency-Key"] = str(uuid.uuid4())
        if self.token:
            headers["Authorization"] = f"Bearer {self.token}"
        if content_type:
            headers["Content-Type"] = content_type
        if accept:
            headers["Accept"] = accept
        timeout = self.timeout + max(0.0, extra_wait)
        attempt = 0
        while True:
            try:
                response = self._http.request(
                    method,
                    url,
                    params=query or None,
                    json=body if data is None else None,
                    data=data,
                    headers=headers,
                    timeout=timeout,
                )
            except (requests.ConnectionError, requests.Timeout):
                if route not in SUBMISSIONS or attempt >= self.retries:
                    raise
                time.sleep(_backoff(attempt))
                attempt += 1
                continue
            status = response.status_code
            if status in (429, 503) and attempt < self.retries:
                delay = _retry_after(response)
                if delay is None:
                    delay = _backoff(attempt)
                if delay <= self.max_retry_wait:
                    attempt += 1
                    response.close()
                    time.sleep(delay)
                    continue
            if status >= 400:
                raise self._problem(response, method)
            return response

    @staticmethod
    def _problem(response: requests.Response, method: str) -> ProblemError:
        problem: Dict[str, Any]
        try:
            parsed = response.json()
        except ValueError:
            parsed = None
        if isinstance(parsed, dict):
            problem = parsed
        else:
            problem = {
                "status": response.status_code,
                "title": response.reason,
                "detail": response.text[:500] if response.text else None,
            }
        return ProblemError(
            response.status_code,
            problem,
            retry_after=_retry_after(response),
            method=method,
            url=response.url,
        )

    def _json(self, route: str, **kwargs: Any) -> Any:
        return self._request(route, **kwargs).json()

    # ------------------------------------------------------------------ following jobs

    def _follow(
        self,
        doc: JSON,
        status_route: str,
        wait: Optional[float],
        started: float,
        progress: Optional[bool],
        label: str,
    ) -> JSON:
        """Polls ``status_route`` for ``doc`` until it ends; returns the succeeded document."""
        bar = None
        if doc.get("status") not in _TERMINAL:
            bar_cls = _optional.tqdm() if progress is not False else None
            if bar_cls is not None:
                bar = bar_cls(total=100, desc=label, unit="%", leave=False, file=sys.stderr)
        try:
            delay = 0.2
            while doc.get("status") not in _TERMINAL:
                if bar is not None:
                    done = int(round(100 * float(doc.get("progress") or 0.0)))
                    bar.update(max(0, done - bar.n))
                elapsed = time.monotonic() - started
                if wait is not None and elapsed >= wait:
                    raise JobTimeout(doc, elapsed)
                pause = delay if wait is None else min(delay, max(0.0, wait - elapsed))
                time.sleep(pause)
                delay = min(delay * 1.5, 2.0)
                doc = self._json(status_route, path={"id": doc["id"]})
            if bar is not None:
                bar.update(100 - bar.n)
        finally:
            if bar is not None:
                bar.close()
        if doc.get("status") != "succeeded":
            raise JobError(doc)
        return doc

    @staticmethod
    def _server_wait(wait: Optional[float]) -> float:
        if wait is None:
            return SERVER_MAX_WAIT_S
        return max(0.0, min(float(wait), SERVER_MAX_WAIT_S))

    # ------------------------------------------------------------------ service

    def health(self) -> JSON:
        """``GET /healthz``: status, version, workers and queued jobs."""
        return self._json("health")

    def openapi(self) -> JSON:
        """The server's OpenAPI document."""
        return self._json("openapi")

    # ------------------------------------------------------------------ simulations

    def simulate(
        self,
        name: Optional[str] = None,
        params: Optional[Params] = None,
        excitation: Optional[Mapping[str, Any]] = None,
        duration_s: float = 5.0,
        sample_rate_hz: float = 200.0,
        tags: Optional[Mapping[str, str]] = None,
        wait: Optional[float] = 30.0,
        *,
        server_wait: Optional[float] = None,
        **extra: Any,
    ) -> JSON:
        """Simulates the 2-DOF model and returns the finished run.

        Args:
            name: run name (default: the excitation kind).
            params: ``m_s``, ``m_u`` [kg], ``k_s``, ``k_t`` [N/m], ``c_s``, ``c_t``
                [N·s/m] and optionally the nonlinear terms ``f_c_s``, ``f_c_u`` [N],
                ``lift_off``, ``bump_stop``.
            excitation: tagged by ``kind``: ``release`` (``displacement_m`` [m], or
                ``from_height_m`` and ``rest_height_m``), ``step``, ``harmonic``, ``cam``,
                ``chirp``, ``bump``, ``road``, ``profile`` or ``none``.
            duration_s: simulated time from the first to the last sample [s].
            sample_rate_hz: rate of the output grid [Hz].
            tags: free-form labels, e.g. ``{"group": "3"}``.
            wait: seconds to wait in all for the run to finish; the server answers
                within 60 s and the client then polls. ``None`` waits as long as it takes.
            server_wait: seconds the server may hold the request before answering 202
                (default: ``wait``, at most 60); the client polls the rest.
            **extra: further fields of the request body (``initial``, ``notes``).

        Returns:
            the run (``id``, ``params``, ``channels``, ``analysis`` ...).

        Raises:
            ProblemError: an invalid request (``invalid_parameters`` with ``pointer``).
            JobError: the simulation failed or was cancelled.
            JobTimeout: it was not done within ``wait``.
        """
        if params is None or excitation is None:
            raise TypeError("simulate() needs params and excitation")
        body = _drop_none(
            {
                "name": name,
                "params": dict(params),
                "excitation": dict(excitation),
                "duration_s": duration_s,
                "sample_rate_hz": sample_rate_hz,
                "tags": dict(tags) if tags else None,
                **extra,
            }
        )
        started = time.monotonic()
        if server_wait is None:
            server_wait = self._server_wait(wait)
        else:
            server_wait = self._server_wait(server_wait)
        run = self._json(
            "simulate", query=_query([("wait", server_wait)]), body=body, extra_wait=server_wait
        )
        return self._follow(run, "run", wait, started, False, "simulation")

    # ------------------------------------------------------------------ experiments

    @staticmethod
    def _upload_query(
        name: Optional[str], test: Optional[str], filename: Optional[str], metadata: Mapping[str, Any]
    ) -> Query:
        pairs: List[Tuple[str, Any]] = [("name", name), ("test", test), ("filename", filename)]
        for key, value in metadata.items():
            if key == "tags":
                continue
            if key == "params" and isinstance(value, Mapping):
                pairs.extend(value.items())
            elif key == "tracks" and isinstance(value, Mapping):
                pairs.extend(value.items())
            else:
                pairs.append((key, value))
        return _query(pairs) + _tag_pairs(metadata.get("tags"))

    def upload_tracker(
        self,
        path: Union[str, os.PathLike],
        name: Optional[str] = None,
        test: Optional[str] = None,
        **metadata: Any,
    ) -> JSON:
        """Uploads a Tracker export (a file exported or table-copied from Tracker) and
        returns the stored experiment run with its analysis and read diagnostics.

        The file is sent as the raw ``text/plain`` body, with the metadata as query
        parameters.

        Args:
            path: the Tracker file.
            name: run name (default: the file name without its extension).
            test: ``free`` (released and left to decay) or ``forced`` (cam-driven).
            **metadata: ``tags`` (a dict, sent as repeated ``tag=KEY:VALUE``),
                ``load_kg`` [kg], ``rpm`` [rev/min], ``lobes``, ``fps`` [1/s], ``units``
                (``m``, ``cm``, ``mm``), ``notes``, ``sprung``/``unsprung`` (track names,
                or ``tracks={"sprung": ...}``), ``params`` (the bench as measured: a dict
                of ``m_s`` [kg], ``k_s`` [N/m] ... sent flat), ``copy``, ``force``,
                ``filename`` (default: the file's name).

        Returns:
            the run; ``duplicate`` is true when the same bytes were stored before.
        """
        file = Path(path)
        data = file.read_bytes()
        filename = metadata.pop("filename", None) or file.name
        query = self._upload_query(name, test, filename, metadata)
        return self._json("upload", query=query, data=data, content_type="text/plain")

    def preview_tracker(
        self,
        path: Union[str, os.PathLike],
        name: Optional[str] = None,
        test: Optional[str] = None,
        **metadata: Any,
    ) -> JSON:
        """What :meth:`upload_tracker` would store, analysed, without storing anything."""
        file = Path(path)
        data = file.read_bytes()
        filename = metadata.pop("filename", None) or file.name
        query = self._upload_query(name, test, filename, metadata)
        return self._json("preview", query=query, data=data, content_type="text/plain")

    # ------------------------------------------------------------------ runs

    def runs(
        self,
        *,
        kind: Optional[str] = None,
        name: Optional[str] = None,
        tags: Union[None, str, Mapping[str, Any], Iterable[str]] = None,
        param: Union[None, str, Mapping[str, Any], Iterable[str]] = None,
        order: Optional[str] = None,
        limit: Optional[int] = 50,
        as_frame: bool = False,
        **filters: QueryValue,
    ) -> Any:
        """Lists runs, newest first (``order="oldest"`` for the other way).

        Args:
            kind: ``simulation`` or ``experiment``.
            name: a case-insensitive part of the name.
            tags: runs with all these tags: ``{"group": "3"}`` or ``"group:3"``.
            param: bounds on parameters, ``{"k_s": (150, 250)}`` [SI units] (either bound
                may be None) or ``"k_s:150:250"``.
            limit: the most runs returned; pages are followed up to it. None: every run.
            as_frame: a pandas DataFrame, one row per run with id, name, kind, status,
                created_at, the parameters, the tags (``tag.KEY``) and the analysed
                ``f_hz`` [Hz] and ``zeta`` of ``z_s``.
            **filters: further query parameters, passed as they are.

        Returns:
            a list of run dicts (or a DataFrame).
        """
        collected: List[JSON] = []
        cursor: Optional[str] = None
        while True:
            page_size = 500 if limit is None else max(1, min(500, limit - len(collected)))
            query = _query(
                [("kind", kind), ("name", name), ("order", order), ("limit", page_size), ("cursor", cursor)]
                + list(filters.items())
            )
            query += _tag_pairs(tags) + _param_pairs(param)
            page = self._json("runs", query=query)
            collected.extend(page.get("runs", []))
            cursor = page.get("next_cursor")
            if not cursor or (limit is not None and len(collected) >= limit):
                break
        if limit is not None:
            collected = collected[:limit]
        if as_frame:
            return _runs_frame(collected)
        return collected

    def run(self, id: str) -> JSON:
        """One run with its parameters, channels and analysis."""
        return self._json("run", path={"id": id})

    def delete_run(self, id: str) -> None:
        """Deletes a run with its samples and job."""
        self._request("delete_run", path={"id": id})

    def samples(
        self,
        run_id: str,
        channels: Optional[Sequence[str]] = ("t", "z_s"),
        as_frame: bool = False,
    ) -> Any:
        """The samples of a run, as columns by name.

        Args:
            run_id: the run.
            channels: channel names, e.g. ``["t", "z_s", "z_u"]`` (``t`` [s], positions
                [m], velocities [m/s], accelerations [m/s²], ``tire_force`` [N]); None for
                every channel of the run.
            as_frame: a pandas DataFrame with one column per channel.

        Returns:
            a dict ``{channel: values}``; the values are numpy float arrays when numpy
            is installed (missing values as NaN), lists otherwise.
        """
        query = _query([("channels", ",".join(channels) if channels else None)])
        columns: Dict[str, List[Optional[float]]] = self._json(
            "samples", path={"id": run_id}, query=query
        )
        if as_frame:
            pd = _optional.require_pandas("samples()")
            return pd.DataFrame({key: _floats(values) for key, values in columns.items()})
        np = _optional.numpy()
        if np is None:
            return columns
        return {key: np.asarray(_floats(values), dtype=float) for key, values in columns.items()}

    def spectrum(self, run_id: str, channel: str = "z_s", points: Optional[int] = None) -> JSON:
        """The amplitude spectrum of a channel: ``frequencies_hz`` [Hz], ``amplitudes_m``
        (in the channel's unit), the ``peak`` ..."""
        query = _query([("channel", channel), ("points", points)])
        return self._json("spectrum", path={"id": run_id}, query=query)

    def original(self, run_id: str) -> bytes:
        """The file an experiment was made from, byte for byte."""
        return self._request("original", path={"id": run_id}).content

    def run_plot(
        self,
        run_id: str,
        path: Union[str, os.PathLike],
        format: str = "svg",
        channel: Optional[str] = None,
        domain: Optional[str] = None,
        width: Optional[int] = None,
        height: Optional[int] = None,
    ) -> Path:
        """Saves the plot of one channel of a run (``format`` ``svg`` or ``png``; width
        and height in pixels) and returns the path written."""
        route = {"svg": "run_plot_svg", "png": "run_plot_png"}.get(format)
        if route is None:
            raise ValueError("format must be 'svg' or 'png'")
        query = _query([("channel", channel), ("domain", domain), ("width", width), ("height", height)])
        content = self._request(route, path={"id": run_id}, query=query).content
        target = Path(path)
        target.write_bytes(content)
        return target

    # ------------------------------------------------------------------ jobs

    def job(self, id: str) -> JSON:
        """A job's status and progress (0–1)."""
        return self._json("job", path={"id": id})

    def cancel_job(self, id: str) -> JSON:
        """Cancels a queued or running job."""
        return self._json("cancel_job", path={"id": id})

    # ------------------------------------------------------------------ comparison

    def compare(
        self,
        ids: Sequence[str],
        channel: str = "z_s",
        reference: Optional[str] = None,
        align: Optional[str] = None,
        points: Optional[int] = None,
    ) -> JSON:
        """Compares 2 to 8 runs on one channel: aligned series on a common time grid [s],
        the differences in frequency [Hz], damping ratio and amplitude [m], and error
        metrics against the reference (default: the first run).

        Args:
            align: ``auto`` (default: each run shifted to match the reference's release)
                or ``none``.
            points: display points per series (default 2000).
        """
        body = _drop_none(
            {"runs": list(ids), "channel": channel, "reference": reference, "align": align, "points": points}
        )
        return self._json("compare", body=body)

    def plot(
        self,
        ids: Sequence[str],
        path: Union[str, os.PathLike],
        format: str = "svg",
        channel: Optional[str] = None,
        reference: Optional[str] = None,
        domain: Optional[str] = None,
        residuals: Optional[bool] = None,
        align: Optional[str] = None,
        width: Optional[int] = None,
        height: Optional[int] = None,
    ) -> Path:
        """Saves the comparison plot of 2 to 8 runs and returns the path written.

        Args:
            format: ``svg`` or ``png``.
            domain: ``time`` (default: overlaid aligned traces) or ``frequency`` (spectra).
            residuals: a residual panel under the time traces (server default: yes).
            width, height: size in pixels.
        """
        route = {"svg": "compare_plot_svg", "png": "compare_plot_png"}.get(format)
        if route is None:
            raise ValueError("format must be 'svg' or 'png'")
        query = _query(
            [
                ("runs", ",".join(ids)),
                ("channel", channel),
                ("reference", reference),
                ("domain", domain),
                ("residuals", residuals),
                ("align", align),
                ("width", width),
                ("height", height),
            ]
        )
        content = self._request(route, query=query).content
        target = Path(path)
        target.write_bytes(content)
        return target

    def aggregate(
        self,
        runs: Optional[Sequence[str]] = None,
        tag: Union[None, str, Mapping[str, Any], Iterable[str]] = None,
    ) -> JSON:
        """Mean, SD and 95 % interval of every analysed quantity of repeated runs (given by
        id, 1 to 200, or by tags, not both), and their mean release-aligned track."""
        if (runs is None) == (tag is None):
            raise ValueError("aggregate() needs runs or tag, not both")
        query = _query([("runs", ",".join(runs) if runs is not None else None)]) + _tag_pairs(tag)
        return self._json("aggregate", query=query)

    # ------------------------------------------------------------------ fits and sweeps

    def fit(
        self,
        experiment_id: str,
        model: Optional[Params] = None,
        free: Sequence[str] = ("k_s", "c_s"),
        wait: Optional[float] = 300.0,
        *,
        bounds: Optional[Mapping[str, Sequence[float]]] = None,
        channels: Optional[Sequence[str]] = None,
        compare_models: Optional[bool] = None,
        excitation: Optional[Mapping[str, Any]] = None,
        lift: Optional[str] = None,
        start: Optional[Mapping[str, float]] = None,
        progress: Optional[bool] = None,
    ) -> JSON:
        """Fits the model to an experiment's track and follows the job to its end.

        Args:
            experiment_id: the experiment run whose track is fitted.
            model: start values of the parameters (and the values of those not free):
                ``m_s``, ``m_u`` [kg], ``k_s``, ``k_t`` [N/m], ``c_s``, ``c_t`` [N·s/m],
                ``f_c_s``, ``f_c_u`` [N] ...
            free: the parameters to fit, among ``m_s m_u k_s c_s k_t c_t f_c_s f_c_u
                offset offset_u t0 z0``.
            wait: seconds to wait in all (None: as long as it takes).
            bounds: ``[lo, hi]`` per free parameter, in its unit.
            channels: ``["z_s"]`` (default) or ``["z_s", "z_u"]``.
            compare_models: also fit viscous and viscous + Coulomb for the model-choice
                table (server default: true).
            excitation: the road excitation that drove the bench (absent for a release).
            lift: ``body`` (default) or ``bench``.
            start: start values of ``offset``, ``offset_u``, ``z0`` [m] and ``t0`` [s].
            progress: show a tqdm progress bar (default: when tqdm is installed).

        Returns:
            the finished fit (``result.fit.estimates`` holds each value with its standard
            error; ``result.fitted_run`` the simulated run of the fitted model).
        """
        if model is None:
            raise TypeError("fit() needs model (the start values)")
        body = _drop_none(
            {
                "experiment": experiment_id,
                "model": dict(model),
                "free": list(free),
                "bounds": {k: list(v) for k, v in bounds.items()} if bounds else None,
                "channels": list(channels) if channels else None,
                "compare_models": compare_models,
                "excitation": dict(excitation) if excitation else None,
                "lift": lift,
                "start": dict(start) if start else None,
            }
        )
        return self._submit_study("fit", "fit_status", body, wait, progress, "fit")

    def get_fit(self, id: str) -> JSON:
        """A fit's status, progress (0–1) and, once succeeded, its result."""
        return self._json("fit_status", path={"id": id})

    def fits(self, status: Optional[str] = None, limit: Optional[int] = None) -> List[JSON]:
        """One page of fits, newest first."""
        return self._json("fits", query=_query([("status", status), ("limit", limit)]))["studies"]

    def sweep(
        self,
        base: Optional[Mapping[str, Any]] = None,
        vary: Optional[Mapping[str, Any]] = None,
        *,
        metrics: Optional[Sequence[str]] = None,
        scale: Optional[Mapping[str, Any]] = None,
        store_traces: Optional[Sequence[int]] = None,
        wait: Optional[float] = 300.0,
        progress: Optional[bool] = None,
        as_frame: bool = False,
    ) -> Any:
        """Runs a parameter sweep and follows the job to its end.

        Args:
            base: the simulation every grid point starts from (the body of
                :meth:`simulate`: ``params``, ``excitation``, ``duration_s`` [s],
                ``sample_rate_hz`` [Hz]).
            vary: per parameter (``m_s m_u k_s c_s k_t c_t f_c_s f_c_u``) a list of values
                in its unit or a range; the grid nests them in this order.
            metrics: which metrics to report (default all: ``body_f_hz``, ``body_zeta``,
                ``a_s_rms_m_s2`` (comfort), ``a_s_wk_rms_m_s2``, ``travel_max_m``,
                ``tire_load_rms_ratio`` (road holding) ...).
            scale: also report at full-car scale (``{"length_scale": 10}``).
            store_traces: indices of grid points whose traces are stored as runs.
            wait: seconds to wait in all (None: as long as it takes).
            progress: show a tqdm progress bar (default: when tqdm is installed).
            as_frame: return the result table as a pandas DataFrame, one row per point.

        Returns:
            the finished sweep (``result.table`` is columnar: ``{"k_s": [...], ...}``),
            or its table as a DataFrame.
        """
        if base is None or vary is None:
            raise TypeError("sweep() needs base and vary")
        body = _drop_none(
            {
                "base": dict(base),
                "vary": dict(vary),
                "metrics": list(metrics) if metrics else None,
                "scale": dict(scale) if scale else None,
                "store_traces": list(store_traces) if store_traces else None,
            }
        )
        study = self._submit_study("sweep", "sweep_status", body, wait, progress, "sweep")
        if as_frame:
            return sweep_frame(study)
        return study

    def get_sweep(self, id: str) -> JSON:
        """A sweep's status, progress (0–1) and, once succeeded, its result."""
        return self._json("sweep_status", path={"id": id})

    def sweeps(self, status: Optional[str] = None, limit: Optional[int] = None) -> List[JSON]:
        """One page of sweeps, newest first (without their tables)."""
        return self._json("sweeps", query=_query([("status", status), ("limit", limit)]))["studies"]

    def _submit_study(
        self,
        route: str,
        status_route: str,
        body: JSON,
        wait: Optional[float],
        progress: Optional[bool],
        label: str,
    ) -> JSON:
        started = time.monotonic()
        # A short server-side wait: the rest is polled, so the progress bar can move.
        server_wait = min(self._server_wait(wait), 2.0)
        study = self._json(route, query=_query([("wait", server_wait)]), body=body, extra_wait=server_wait)
        return self._follow(study, status_route, wait, started, progress, label)

    # ------------------------------------------------------------------ calculators

    def design(
        self,
        m_s: float,
        m_u: float,
        k_t: float,
        target_f_hz: float,
        target_zeta: float,
        c_t: Optional[float] = None,
    ) -> JSON:
        """``k_s`` [N/m] and ``c_s`` [N·s/m] that give the body mode a natural frequency
        ``target_f_hz`` [Hz] and damping ratio ``target_zeta`` (0 < ζ ≤ 0.95), for masses
        ``m_s``, ``m_u`` [kg], tire stiffness ``k_t`` [N/m] and damping ``c_t`` [N·s/m].

        Returns ``exact`` and ``one_dof`` springs, the designed ``params`` and its
        ``modal`` table."""
        body = _drop_none(
            {
                "m_s": m_s,
                "m_u": m_u,
                "k_t": k_t,
                "c_t": c_t,
                "target_f_hz": target_f_hz,
                "target_zeta": target_zeta,
            }
        )
        return self._json("design", body=body)

    def scale(
        self,
        params: Params,
        length_scale: float = 10.0,
        *,
        mass_scale: Optional[float] = None,
        time_scaling: Optional[str] = None,
        direction: Optional[str] = None,
        metrics: Optional[Mapping[str, float]] = None,
    ) -> JSON:
        """Maps a parameter set (and metrics) between the bench and a full car.

        Args:
            params: the parameter set [kg, N/m, N·s/m].
            length_scale: λ_L = full-car length / bench length (10 for the 1:10 bench).
            mass_scale: λ_M = full-car mass / bench mass (default λ_L³).
            time_scaling: ``froude`` (default: time scales with √λ_L) or ``frequency``.
            direction: ``to_full`` (default: bench to car) or ``to_model``.
            metrics: values to map, named by their unit suffix (``body_f_hz``,
                ``travel_max_m``, ``a_s_rms_m_s2`` ...) or dimensionless (``zeta``).
        """
        scale = _drop_none(
            {"length_scale": length_scale, "mass_scale": mass_scale, "time_scaling": time_scaling}
        )
        body = _drop_none(
            {
                "params": dict(params),
                "scale": scale,
                "direction": direction,
                "metrics": dict(metrics) if metrics else None,
            }
        )
        return self._json("scale", body=body)

    def modal(
        self,
        params: Params,
        f_min_hz: Optional[float] = None,
        f_max_hz: Optional[float] = None,
        points: Optional[int] = None,
    ) -> JSON:
        """The modes (undamped, natural and damped frequencies [Hz], damping ratios) and the
        frequency response from ``f_min_hz`` (default 0.1 Hz) to ``f_max_hz`` (default
        50 Hz) at ``points`` log-spaced frequencies (default 500)."""
        body = _drop_none(
            {"params": dict(params), "f_min_hz": f_min_hz, "f_max_hz": f_max_hz, "points": points}
        )
        return self._json("modal", body=body)

    # ------------------------------------------------------------------ accounts

    def session(self) -> JSON:
        """Who the caller is: ``mode`` (``personal`` or ``class``), ``username``,
        ``credential`` and the ``courses`` with the caller's role in each."""
        return self._json("session")

    def login(self, username: str, password: str) -> JSON:
        """Signs in with a password; the session cookie is kept for later calls."""
        self._courses = None
        return self._json("login", body={"username": username, "password": password})

    def logout(self) -> None:
        """Ends the page session started by :meth:`login`."""
        self._request("logout")

    def tokens(self) -> List[JSON]:
        """The caller's API tokens (never their secrets)."""
        return self._json("tokens")

    def create_token(
        self,
        name: str,
        scopes: Union[None, str, Sequence[str]] = None,
        expires_at: Optional[str] = None,
    ) -> JSON:
        """Creates an API token for the caller; its secret (``token``) is in this answer
        only.

        Args:
            name: what it is for (``lab PC``).
            scopes: e.g. ``["runs:read"]`` or ``"runs:read runs:write"`` (default
                ``runs:read runs:write``; never more than the caller holds).
            expires_at: RFC 3339 instant (default: the end of the course's term).
        """
        if scopes is not None and not isinstance(scopes, str):
            scopes = " ".join(scopes)
        body = _drop_none({"name": name, "scopes": scopes, "expires_at": expires_at})
        return self._json("create_token", body=body)

    def revoke_token(self, id: str) -> JSON:
        """Revokes one of the caller's tokens by its id."""
        return self._json("revoke_token", path={"id": id})

    # ------------------------------------------------------------------ class

    def course_id(self, course: str) -> str:
        """The id of a course given by id or by code (``VD-101``), among the caller's."""
        if _HEX_ID.match(course):
            return course
        if self._courses is None:
            self._courses = list(self.session().get("courses") or [])
        for membership in self._courses:
            if membership.get("code") == course or membership.get("course_id") == course:
                return str(membership["course_id"])
        return course

    def course(self, course_id: str) -> JSON:
        """A course the caller is in (by id or code)."""
        return self._json("course", path={"id": self.course_id(course_id)})

    def course_summary(self, course_id: str, format: str = "json", as_frame: bool = False) -> Any:
        """The class summary (instructors and TAs): one row per team and condition with the
        measured frequency [Hz] and damping ratio (mean, SD, 95 % interval), the model's
        values, the difference [%], fitted values and flags.

        Args:
            course_id: the course's id or code.
            format: ``json`` (a dict with ``rows`` and ``thresholds``) or ``csv`` (text).
            as_frame: the rows as a pandas DataFrame (nested values flattened with
                dots: ``frequency_hz.mean``).
        """
        cid = self.course_id(course_id)
        if format == "csv":
            text = self._request("course_summary", path={"id": cid}, query=[("format", "csv")]).text
            if as_frame:
                return _optional.require_pandas("course_summary()").read_csv(io.StringIO(text))
            return text
        if format != "json":
            raise ValueError("format must be 'json' or 'csv'")
        summary = self._json("course_summary", path={"id": cid})
        if as_frame:
            pd = _optional.require_pandas("course_summary()")
            return pd.json_normalize(summary.get("rows", []))
        return summary

    def course_export(self, course_id: str, format: str = "json", as_frame: bool = False) -> Any:
        """The course's runs (instructors): one record per run with team, author, kind,
        condition, parameters [SI] and analysed quantities.

        Args:
            course_id: the course's id or code.
            format: ``json`` (a list of dicts) or ``csv`` (the text of ``export.csv``).
            as_frame: a pandas DataFrame instead.
        """
        cid = self.course_id(course_id)
        if format == "csv":
            text = self._request("course_export_csv", path={"id": cid}).text
            if as_frame:
                return _optional.require_pandas("course_export()").read_csv(io.StringIO(text))
            return text
        if format != "json":
            raise ValueError("format must be 'json' or 'csv'")
        records = self._json("course_export_json", path={"id": cid})
        if as_frame:
            return _optional.require_pandas("course_export()").DataFrame.from_records(records)
        return records

    def roster(self, course_id: str) -> List[JSON]:
        """The course's people (staff only)."""
        return self._json("course_roster", path={"id": self.course_id(course_id)})

    def create_bench_token(self, course_id: str, team: str, name: str) -> JSON:
        """A bench token of one team (instructors; ``runs:read runs:write``); the secret
        (``token``) is in this answer only."""
        return self._json(
            "course_bench_token", path={"id": self.course_id(course_id)}, body={"team": team, "name": name}
        )


# ---------------------------------------------------------------------- tables


def _floats(values: Sequence[Optional[float]]) -> List[float]:
    return [float("nan") if v is None else v for v in values]


def _z_s_free(run: Mapping[str, Any]) -> Tuple[Optional[float], Optional[float]]:
    analysis = (run.get("analysis") or {}).get("z_s") or {}
    for kind in ("free", "forced"):
        part = analysis.get(kind)
        if isinstance(part, Mapping):
            f = part.get("natural_frequency_hz", part.get("frequency_hz"))
            zeta = part.get("damping_ratio")
            return f, zeta
    return None, None


def run_row(run: Mapping[str, Any]) -> JSON:
    """A run flattened to one table row: id, name, kind, status, created_at, n_samples,
    duration_s [s], the parameters (``m_s`` [kg] ...), the tags as ``tag.KEY``, and the
    analysed ``f_hz`` [Hz] and ``zeta`` of ``z_s`` (None when not analysed)."""
    row: JSON = {key: run.get(key) for key in ("id", "name", "kind", "status", "created_at", "n_samples", "duration_s")}
    for key, value in (run.get("params") or {}).items():
        if not isinstance(value, (dict, list)):
            row[key] = value
    for key, value in (run.get("tags") or {}).items():
        row[f"tag.{key}"] = value
    row["f_hz"], row["zeta"] = _z_s_free(run)
    return row


def _runs_frame(runs: Sequence[Mapping[str, Any]]) -> Any:
    pd = _optional.require_pandas("runs()")
    return pd.DataFrame([run_row(run) for run in runs])


def sweep_frame(study: Mapping[str, Any]) -> Any:
    """The table of a finished sweep as a pandas DataFrame, columns in the server's order."""
    pd = _optional.require_pandas("sweep()")
    result = study.get("result") or {}
    table = result.get("table") or {}
    columns = result.get("columns") or list(table)
    return pd.DataFrame({name: table[name] for name in columns if name in table})


def sweep_rows(study: Mapping[str, Any]) -> List[JSON]:
    """The table of a finished sweep as a list of dicts, one per grid point."""
    result = study.get("result") or {}
    table = result.get("table") or {}
    columns = [c for c in (result.get("columns") or list(table)) if c in table]
    n = int(result.get("points") or (len(table[columns[0]]) if columns else 0))
    return [{name: table[name][i] for name in columns} for i in range(n)]


def dumps(doc: Any) -> str:
    """A document as indented JSON text (for printing)."""
    return json.dumps(doc, indent=2, sort_keys=True)
