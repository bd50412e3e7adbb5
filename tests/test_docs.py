"""scenes/README.md documents every key of the schema, with its unit and default."""
from comparison import docs, schema


def test_scene_readme_is_generated_from_the_schema():
    assert docs.main(check=True), "scenes/README.md is stale: run `make docs`"


def test_every_key_has_a_doc_and_a_known_type():
    for key in schema.load().keys.values():
        assert key.doc and key.type in ("string", "number", "integer", "boolean", "number-array")
        assert key.table in schema.load().tables
