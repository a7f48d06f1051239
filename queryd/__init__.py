"""queryd: the zenoh-served open-vocabulary object query daemon, its client and its evaluation."""
from ._client import Answer, AskResult, Client, Pin, Rejected
from ._engine import EngineConfig, Localization, ObjectHit, QueryEngine
from ._errors import (BadRequestError, DamagedMapError, NoDaemonError, QuerydError, RemoteError, UntrustedReplyError,
                      UsageError)
from ._request import QueryRequest, parse_request, parse_selector_parameters
from ._server import QueryServer
from ._zconfig import make_config

__all__ = ["Answer", "AskResult", "Client", "Pin", "Rejected", "DamagedMapError", "UntrustedReplyError", "UsageError",
           "parse_selector_parameters", "EngineConfig", "Localization", "ObjectHit", "QueryEngine", "BadRequestError",
           "NoDaemonError", "QuerydError", "RemoteError", "QueryRequest", "parse_request", "QueryServer", "make_config"]
