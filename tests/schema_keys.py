"""schema_keys.py: the key names a JSON Schema describes, for the tests
that hold a schema to what it describes (tests/dsl/yaml11_round_trip.py:
the scene schema; tests/e2e/dataset_reference.py: the dataset's)."""


def schema_keys(node, found):
    """Adds to `found` every name under a "properties" object, anywhere in
    the schema `node`, and returns it."""
    if isinstance(node, dict):
        for key, value in node.items():
            if key == "properties" and isinstance(value, dict):
                found.update(value.keys())
            schema_keys(value, found)
    elif isinstance(node, list):
        for item in node:
            schema_keys(item, found)
    return found
