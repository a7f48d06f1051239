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
    (b'{"text": "a", "start": [1, 2, NaN]}', "NaN"),
    (b'{"text": "a", "start": [1, 2, -Infinity]}', "-Infinity"),
    (b'{"text": "a", "start": [1, 2, 1e400]}', "'start'"),            # a float literal past float range: inf
    (b'{"text": "swivel chair", "start": [1' + b"0" * 400 + b', 0, 0]}', "integer literal of 401 digits"),
    (b'{"text": "a", "max_results": 1' + b"0" * 5000 + b'}', "digits"),
    (b'{"text": "\\ud800"}', "lone surrogate (U+D800)"),
    (b'{"text": "desk \\udfff lamp"}', "lone surrogate (U+DFFF) at character 5"),
    (b'{"text": "desk\\u0000"}', "control character U+0000"),
    (b'{"text": "a", "start": [true, 0, 0]}', "'start'"),
    (b'{"text": "a", "start": "1,2,3"}', "'start'"),
    (b'{"text": "a", "start": [1, 2, 3, 4]}', "'start'"),
    (b'{"text": "a", "plan": 1}', "'plan'"),
    (b'{"text": "a", "max_results": 2.5}', "'max_results'"),
    (b'{"text": {"$ne": null}}', "'text' must be a string"),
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


def test_start_in_range_is_accepted_as_floats():
    r = parse_request(b'{"text": "a", "start": [1' + b"0" * 20 + b', -2, 3.5]}')
    assert r.start == (1e20, -2.0, 3.5) and all(isinstance(v, float) for v in r.start)


def test_selector_parameters_are_validated_like_a_payload():
    from queryd import parse_selector_parameters

    r = parse_selector_parameters({"text": "desk", "plan": "false"})
    assert r == parse_request(b'{"text": "desk", "plan": false}')
    r = parse_selector_parameters({"text": "office%20chair", "start": "0.5,1,0.3", "max_results": "2"})
    assert r.text == "office chair" and r.start == (0.5, 1.0, 0.3) and r.max_results == 2
    assert parse_selector_parameters(dict(kv.split("=") for kv in r.to_selector_parameters().split(";"))) == r
    for params, fragment in [({"plan": "false"}, "missing required field 'text'"),
                             ({"text": "a", "plan": "no"}, "'plan' must be true or false"),
                             ({"text": "a", "start": "1,2"}, "'start'"),
                             ({"text": "a", "start": "1,2,nan"}, "'start'"),
                             ({"text": "a", "start": "x,2,3"}, "'start' must be X,Y,Z"),
                             ({"text": "a", "max_results": "0"}, "'max_results'"),
                             ({"text": "a", "max_results": "1" + "0" * 40}, "'max_results'"),
                             ({"text": "%ED%A0%80"}, "not UTF-8"),
                             ({"text": "x" * 201}, "1 to 200"),
                             ({"text": "a" * 20000}, "limit")]:
        with pytest.raises(BadRequestError) as exc:
            parse_selector_parameters(params)
        assert fragment in str(exc.value), (params, str(exc.value))


def test_everything_accepted_is_valid_against_the_request_schema():
    """The validation is stricter than schemas/query_request.schema.json, never looser (2000 fuzzed cases)."""
    import jsonschema

    from queryd import parse_selector_parameters
    from schemas import load_schema

    from ._fuzz import generate

    schema = load_schema("query_request")
    accepted = 0
    for _family, payload, params in generate(2000, seed=5):
        try:
            if params and not payload:
                r = parse_selector_parameters(dict(kv.partition("=")[::2] for kv in params.split(";") if kv))
            else:
                r = parse_request(payload)
        except BadRequestError:
            continue
        accepted += 1
        jsonschema.validate(r.to_json(), schema)
        if payload:
            jsonschema.validate(json.loads(payload), schema)
    assert accepted > 20
