"""queryd: the zenoh-served open-vocabulary object query daemon, its client and its evaluation."""
from ._client import Answer, Client
from ._engine import EngineConfig, Localization, ObjectHit, QueryEngine
from ._errors import BadRequestError, NoDaemonError, QuerydError, RemoteError
from ._request import QueryRequest, parse_request
from ._server import QueryServer
from ._zconfig import make_config

__all__ = ["Answer", "Client", "EngineConfig", "Localization", "ObjectHit", "QueryEngine", "BadRequestError",
           "NoDaemonError", "QuerydError", "RemoteError", "QueryRequest", "parse_request", "QueryServer", "make_config"]
