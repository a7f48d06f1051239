import json

import pytest

from queryd import BadRequestError, parse_request


def test_valid_request_defaults():
    r = parse_request(json.dumps({"text": "  office chair "}).encode())
    assert r.text == "office chair" and r.plan is True and r.start is None and r.max_results == 5


def test_full_request():
    r = parse_request(json.dumps({"text": "sofa", "start": [0.5, 1, 0.3], "plan": False, "max_results": 2}).encode())
    assert r.start == (0.5, 1.0, 0.3) and r.plan is False and r.max_results == 2


@pytest.mark.parametrize("payload, fragment", [
    (b"\xff\xfe\x00", "UTF-8"),
    (b"not json", "not JSON"),
    (b"[1, 2]", "JSON object"),
    (b"{}", "missing required field 'text'"),
    (json.dumps({"text": 3}).encode(), "'text' must be a string"),
    (json.dumps({"text": ""}).encode(), "1 to 200"),
    (json.dumps({"text": "x" * 201}).encode(), "1 to 200"),
    (json.dumps({"text": "a", "start": [1, 2]}).encode(), "'start'"),
    (json.dumps({"text": "a", "start": [1, 2, "x"]}).encode(), "'start'"),
    (b'{"text": "a", "start": [1, 2, NaN]}', "'start'"),
    (json.dumps({"text": "a", "plan": "yes"}).encode(), "'plan'"),
    (json.dumps({"text": "a", "max_results": 0}).encode(), "'max_results'"),
    (json.dumps({"text": "a", "max_results": True}).encode(), "'max_results'"),
    (b"[" * 100000 + b"]" * 100000, "limit"),
    (b"[" * 5000 + b"]" * 5000, "nested too deeply"),
])
def test_bad_requests_name_the_problem(payload, fragment):
    with pytest.raises(BadRequestError) as exc:
        parse_request(payload)
    assert fragment in str(exc.value)
