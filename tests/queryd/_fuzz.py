"""Seeded generator of hostile and clumsy query requests (JSON payloads and selector parameters).

Shared by tests/queryd/test_hardening.py (a few hundred cases in the suite) and bench/bench_hardening.py (more).
Each case is (kind, payload bytes, selector parameters or ""), kind naming the family it came from.
"""
from __future__ import annotations

import json
import random

GOOD_TEXTS = ["swivel chair", "whiteboard", "tablet", "backpack", "desk lamp", "monitor", "purple elephant"]

_UNICODE = ["\u00e9", "\u4e2d\u6587", "\U0001f600", "\u202e", "\ufeff", "\u0301", "\u200b", "\uffff", "\U0010ffff"]


def _json_escape_surrogate(rng: random.Random) -> str:
    return f"\\u{rng.randrange(0xD800, 0xE000):04x}"


def _text_value(rng: random.Random) -> str:
    """A JSON literal (source text) for the 'text' field."""
    r = rng.random()
    if r < 0.15:
        return json.dumps(rng.choice(GOOD_TEXTS))
    if r < 0.3:   # lone or swapped surrogates, written as JSON escapes (a Python str could not hold them as UTF-8)
        return '"' + rng.choice(GOOD_TEXTS[:3]) + _json_escape_surrogate(rng) * rng.randrange(1, 3) + '"'
    if r < 0.4:
        return json.dumps("".join(rng.choice(_UNICODE) for _ in range(rng.randrange(1, 40))), ensure_ascii=False)
    if r < 0.5:
        return json.dumps("".join(chr(rng.randrange(0, 32)) for _ in range(rng.randrange(1, 5))) + "desk")
    if r < 0.6:
        return json.dumps("x" * rng.choice([0, 1, 199, 200, 201, 5000]))
    if r < 0.65:
        return json.dumps("   \t\n ")
    return rng.choice(["null", "true", "0", "-1", "1e400", "[]", '["desk"]', "{}", '{"$ne": null}', "NaN",
                       "1" + "0" * rng.randrange(20, 600)])


def _number_literal(rng: random.Random) -> str:
    return rng.choice(["0", "-0", "1.5", "-3", "1e400", "-1e400", "1e-400", "NaN", "Infinity", "-Infinity",
                       "1" + "0" * rng.randrange(30, 800), "-" + "9" * rng.randrange(30, 400), '"1"', "true",
                       "null", "[]", "{}", "0.1e1", "123456789012345678901234567890", "1E+308", "2e308"])


def _start_value(rng: random.Random) -> str:
    r = rng.random()
    if r < 0.2:
        return json.dumps([round(rng.uniform(-3, 3), 3) for _ in range(3)])
    if r < 0.7:
        n = rng.choice([3, 3, 3, 0, 2, 4, 100])
        return "[" + ",".join(_number_literal(rng) for _ in range(n)) + "]"
    return rng.choice(['"0,0,0"', "null", "{}", '{"x": 1}', "[[1,2,3]]", "true", "7"])


def _plan_value(rng: random.Random) -> str:
    return rng.choice(["false", "false", "true", '"false"', "0", "1", "null", "[]", "NaN"])


def _max_results_value(rng: random.Random) -> str:
    return rng.choice(["1", "5", "100", "0", "-1", "101", "2.5", "true", '"3"', "null", "1e2",
                       "1" + "0" * rng.randrange(20, 500), "Infinity"])


def _object_payload(rng: random.Random) -> bytes:
    fields = [f'"text": {_text_value(rng)}'] if rng.random() < 0.9 else []
    if rng.random() < 0.6:
        fields.append(f'"start": {_start_value(rng)}')
    fields.append(f'"plan": {_plan_value(rng)}' if rng.random() < 0.8 else '"plan": false')
    if rng.random() < 0.5:
        fields.append(f'"max_results": {_max_results_value(rng)}')
    if rng.random() < 0.2:
        fields.append(f'"extra_{rng.randrange(99)}": {_number_literal(rng)}')
    if rng.random() < 0.1:   # a duplicate key: JSON keeps the last
        fields.append(f'"text": {_text_value(rng)}')
    rng.shuffle(fields)
    return ("{" + ", ".join(fields) + "}").encode("utf-8", "surrogatepass")


def _mutate(rng: random.Random, data: bytes) -> bytes:
    b = bytearray(data)
    for _ in range(rng.randrange(1, 4)):
        op = rng.random()
        if op < 0.4 and b:
            b[rng.randrange(len(b))] = rng.randrange(256)
        elif op < 0.7 and b:
            del b[rng.randrange(len(b)):]
        else:
            i = rng.randrange(len(b) + 1)
            b[i:i] = rng.choice([b"\x00", b"\xff", b"\xed\xa0\x80", b"{", b"[", b'"', b"\\", b"\\ud800", b"NaN"])
    return bytes(b)


def _selector(rng: random.Random) -> str:
    parts = []
    if rng.random() < 0.9:
        parts.append("text=" + rng.choice(["desk", "office%20chair", "%ED%A0%80", "%ff", "", "%", "a%2", "x" * 300,
                                           "tablet", "%00lamp"]))
    if rng.random() < 0.7:
        parts.append("plan=" + rng.choice(["false", "true", "no", "", "FALSE"]))
    if rng.random() < 0.5:
        parts.append("start=" + rng.choice(["0,0,0", "1,2", "nan,0,0", "inf,0,0", "a,b,c", "1e400,0,0", ""]))
    if rng.random() < 0.4:
        parts.append("max_results=" + rng.choice(["3", "0", "-1", "1" + "0" * 60, "x", ""]))
    return ";".join(parts)


def generate(n: int, *, seed: int) -> list[tuple[str, bytes, str]]:
    """n cases: (family, payload, selector parameters). Families: object, mutated, bytes, big, nested, selector,
    both (payload and parameters together)."""
    rng = random.Random(seed)
    out: list[tuple[str, bytes, str]] = []
    for _ in range(n):
        r = rng.random()
        if r < 0.45:
            out.append(("object", _object_payload(rng), ""))
        elif r < 0.65:
            out.append(("mutated", _mutate(rng, _object_payload(rng)), ""))
        elif r < 0.72:
            out.append(("bytes", bytes(rng.randrange(256) for _ in range(rng.randrange(0, 200))), ""))
        elif r < 0.76:
            # (up to zenoh's message cap of the daemon: a larger one is dropped unanswered, see test_oversized...)
            out.append(("big", b'{"text": "' + b"a" * rng.choice([16 * 1024, 100_000, 1_000_000]) + b'"}', ""))
        elif r < 0.8:
            depth = rng.choice([100, 1000, 5000])
            out.append(("nested", b'{"text": "desk", "start": ' + b"[" * depth + b"]" * depth + b"}", ""))
        elif r < 0.96:
            out.append(("selector", b"", _selector(rng)))
        else:
            out.append(("both", b'{"text": "desk"}', "text=desk"))
    return out
