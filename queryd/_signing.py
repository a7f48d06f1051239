"""Ed25519-signed replies: a client that pins a daemon's public key rejects any reply the daemon did not sign.

A zid pin can be defeated by a peer that configures the daemon's zenoh id as its own; a signature cannot be made
without the daemon's private key. The signed message binds the reply to the exact request bytes the client sent
(which carry a fresh `nonce` when the client verifies), so an old signed reply cannot be replayed for a new query:

    DOMAIN || sha256(key expression) || sha256(request bytes) || sha256(reply bytes)

(request bytes: the JSON payload, or `?` + the selector parameters when the request came as those.) Answers carry the signature in the zenoh reply attachment (`{"alg": "ed25519", "public_key": HEX, "signature":
HEX}`); error replies, which zenoh sends without an attachment, carry `public_key` and `signature` inside their
JSON, the reply bytes then being the error object without `signature`, canonical (keys sorted, separators
(",", ":"), ASCII escapes; it holds only strings and nulls, so every JSON library writes it alike).
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from ._errors import UsageError

ALG = "ed25519"
DOMAIN = b"goslam-reply-v1\0"


def _message(*, key_expr: str, request: bytes, reply: bytes) -> bytes:
    return (DOMAIN + hashlib.sha256(key_expr.encode()).digest() + hashlib.sha256(request).digest()
            + hashlib.sha256(reply).digest())


def canonical_error_bytes(error: dict) -> bytes:
    body = {k: v for k, v in error.items() if k != "signature"}
    return json.dumps(body, sort_keys=True, separators=(",", ":"), ensure_ascii=True).encode()


class ReplySigner:
    """A daemon's Ed25519 key: generated per run, or kept in a file so clients can pin it across restarts."""

    def __init__(self, seed: bytes) -> None:
        from nacl.signing import SigningKey

        self._key = SigningKey(seed)
        self.public_key: str = self._key.verify_key.encode().hex()

    @classmethod
    def generate(cls) -> "ReplySigner":
        return cls(os.urandom(32))

    @classmethod
    def from_file(cls, path: Path, *, flag: str = "--sign-key") -> "ReplySigner":
        """The key in `path` (64 hex digits, the private seed); created (mode 0600, atomically) when missing."""
        if path.exists():
            try:
                seed = bytes.fromhex(path.read_text(encoding="ascii").strip())
            except (OSError, ValueError, UnicodeDecodeError):
                seed = b""
            if len(seed) != 32:
                raise UsageError(flag, f"{path} does not hold an Ed25519 key (64 hex digits)")
            return cls(seed)
        if not path.parent.is_dir():
            raise UsageError(flag, f"directory {path.parent} does not exist")
        seed = os.urandom(32)
        tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)   # a private key stays private
        with os.fdopen(fd, "w", encoding="ascii") as f:
            f.write(seed.hex() + "\n")
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
        return cls(seed)

    def attachment(self, *, key_expr: str, request: bytes, reply: bytes) -> bytes:
        sig = self._key.sign(_message(key_expr=key_expr, request=request, reply=reply)).signature
        return json.dumps({"alg": ALG, "public_key": self.public_key, "signature": sig.hex()}).encode()

    def sign_error(self, error: dict, *, request: bytes) -> dict:
        body = {**error, "public_key": self.public_key}
        sig = self._key.sign(_message(key_expr="", request=request,
                                      reply=canonical_error_bytes(body))).signature
        return {**body, "signature": sig.hex()}


def _check(public_key: str, signature: str, message: bytes) -> bool:
    from nacl.exceptions import BadSignatureError
    from nacl.signing import VerifyKey

    try:
        VerifyKey(bytes.fromhex(public_key)).verify(message, bytes.fromhex(signature))
        return True
    except (BadSignatureError, ValueError, TypeError):
        return False


def signer_of_answer(attachment: bytes | None, *, key_expr: str, request: bytes, reply: bytes) -> str | None:
    """The public key that validly signed this answer, or None (unsigned, malformed or a bad signature)."""
    if not attachment:
        return None
    try:
        meta = json.loads(attachment)
        pk, sig = str(meta["public_key"]), str(meta["signature"])
        if meta.get("alg") != ALG:
            return None
    except (ValueError, KeyError, TypeError):
        return None
    return pk if _check(pk, sig, _message(key_expr=key_expr, request=request, reply=reply)) else None


def signer_of_error(error: dict, *, request: bytes) -> str | None:
    """The public key that validly signed this error reply, or None. (zenoh sends an error without its key
    expression, so the message binds the request alone: key_expr is empty.)"""
    pk, sig = error.get("public_key"), error.get("signature")
    if not isinstance(pk, str) or not isinstance(sig, str):
        return None
    return pk if _check(pk, sig, _message(key_expr="", request=request,
                                          reply=canonical_error_bytes(error))) else None
