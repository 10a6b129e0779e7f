"""The experiment's web application (FastAPI): the page, its files and a small JSON API.

    GET  /                                        the page (static/index.html)
    GET  /static/NAME                             its scripts and style (that folder only)
    POST /api/participants                        join: {age_range?, handedness?} -> token
    GET  /api/participants/TOKEN                  where they are: next trial, total, done
    GET  /api/participants/TOKEN/trials/K         trial K (only the next one) and its stimulus
    POST /api/participants/TOKEN/trials/K/answer  {press_time, chosen, client} -> next
    GET  /api/admin/status                        participants and answers so far  } with
    GET  /api/admin/export                        every participant and answer     } the
    GET  /api/admin/participants/TOKEN/plan       their trials' ESEC timing        } admin
                                                  (for simulated participants)     } token

Every error is a 4xx (5xx for a fault of ours) with a one-line JSON body ``{"error":
"..."}``, never a traceback. The admin token is given to ``create_app`` (``serve``
passes $ESEC_ADMIN_TOKEN) or made at start-up, and printed by ``serve``; it is sent as
``Authorization: Bearer TOKEN``.
"""
from __future__ import annotations

import json
import logging
import os
import secrets

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, ConfigDict, Field
from starlette.exceptions import HTTPException

from esec_drake.human_study.experiment import Experiment, NotFound
from esec_drake.human_study.store import Conflict

STATIC = os.path.join(os.path.dirname(__file__), "static")
MAX_BODY = 16 * 1024   # bytes: a join or an answer is a few hundred
log = logging.getLogger("esec")


class Join(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    age_range: str | None = Field(default=None, max_length=16)
    handedness: str | None = Field(default=None, max_length=16)


class Answer(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    press_time: float | None = Field(description="s on the stimulus's clock; null: no press")
    chosen: str = Field(max_length=40)
    # the browser's own clock (ms since the epoch) at the trial's moments, and the like
    client: dict[str, float | int | str | None] = Field(default_factory=dict, max_length=16)


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse({"error": " ".join(str(message).split())}, status_code=status,
                        headers={"Cache-Control": "no-store"})


def _validation_message(exc: RequestValidationError) -> str:
    first = exc.errors()[0] if exc.errors() else {}
    where = ".".join(x for x in first.get("loc", ())[1:] if isinstance(x, str))
    return f"{where}: {first.get('msg', 'invalid')}" if where else first.get("msg", "invalid")


def create_app(experiment: Experiment, admin_token: str | None = None) -> FastAPI:
    """The application serving ``experiment``; ``admin_token`` (made if None) guards the
    admin endpoints: ``app.state.admin_token``."""
    app = FastAPI(title="ESEC human experiment", docs_url=None, redoc_url=None,
                  openapi_url=None)
    app.state.admin_token = admin_token or secrets.token_urlsafe(16)
    app.state.experiment = experiment

    @app.exception_handler(HTTPException)
    async def http_error(request, exc):
        return _error(exc.status_code, exc.detail)

    @app.exception_handler(RequestValidationError)
    async def invalid(request, exc):
        return _error(422, _validation_message(exc))

    @app.exception_handler(Exception)
    async def fault(request, exc):   # ours: logged with its traceback, one line out
        log.exception("%s %s", request.method, request.url.path)
        return _error(500, "internal error")

    @app.middleware("http")
    async def limits(request: Request, call_next):
        length = request.headers.get("content-length")
        if request.method in ("POST", "PUT", "PATCH") and length is None:
            return _error(411, "a request body needs its Content-Length")
        if length is not None and (not length.isdigit() or int(length) > MAX_BODY):
            return _error(413, f"request body over {MAX_BODY} bytes")
        response = await call_next(request)
        if request.url.path.startswith("/api/"):
            response.headers["Cache-Control"] = "no-store"
        return response

    def admin(request: Request) -> None:
        given = request.headers.get("authorization", "")
        if not secrets.compare_digest(given.encode(), f"Bearer {app.state.admin_token}".encode()):
            raise HTTPException(401, "the admin token is missing or wrong "
                                "(Authorization: Bearer TOKEN, printed by serve)")

    def rules(call, *args):
        """``experiment`` rule errors as HTTP errors."""
        try:
            return call(*args)
        except NotFound as e:
            raise HTTPException(404, str(e)) from None
        except Conflict as e:
            raise HTTPException(409, str(e)) from None
        except ValueError as e:
            raise HTTPException(422, str(e)) from None

    app.mount("/static", StaticFiles(directory=STATIC), name="static")

    @app.get("/")
    def page():
        return FileResponse(os.path.join(STATIC, "index.html"),
                            headers={"Cache-Control": "no-cache"})

    @app.post("/api/participants")
    def join(body: Join):
        token = rules(experiment.join, body.age_range, body.handedness)
        return {"token": token, **experiment.status(token)}

    @app.get("/api/participants/{token}")
    def status(token: str):
        return rules(experiment.status, token)

    @app.get("/api/participants/{token}/trials/{index}")
    def trial(token: str, index: int):
        header, stimulus = rules(experiment.trial, token, index)
        return Response('{"trial":' + json.dumps(header) + ',"stimulus":' + stimulus + "}",
                        media_type="application/json")

    @app.post("/api/participants/{token}/trials/{index}/answer")
    def answer(token: str, index: int, body: Answer):
        return rules(experiment.answer, token, index, body.press_time, body.chosen, body.client)

    @app.get("/api/admin/status")
    def admin_status(request: Request):
        admin(request)
        return {"config": experiment.config, **experiment.store.counts()}

    @app.get("/api/admin/export")
    def export(request: Request):
        admin(request)
        store = experiment.store
        return {"config": store.config(), "participants": store.participants(),
                "answers": store.answers()}

    @app.get("/api/admin/participants/{token}/plan")
    def plan(token: str, request: Request):
        admin(request)
        return rules(experiment.esec_plan, token)

    return app
