"""Every recipe key with its type, default and docstring (`pegrl train --help-config`).

The schema documents each field with the string literal that follows it (the convention
of attribute docstrings); this module reads them from the source of the schema's modules,
so the help and the code cannot drift apart.
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
from dataclasses import dataclass
from typing import Any

from pegrl.config import envs, learning, phases, schema, sim
from pegrl.config.schema import RecipeConfig

SCHEMA_MODULES = (schema, sim, phases, envs, learning)
"""The modules whose dataclasses make up a recipe (`RecipeConfig` and its sections)."""


@dataclass(frozen=True)
class FieldDoc:
    """One recipe key."""

    key: str
    """Dotted key, e.g. `train.replay.batch_size`."""
    type: str
    default: Any
    """The default value (None: derived from the geometry when `derived`, else none)."""
    doc: str
    derived: bool = False
    """True for a value the geometry derives (`RecipeConfig.derived_keys`)."""


def _attribute_docstrings() -> dict[str, dict[str, str]]:
    """{class name: {field name: docstring}} read from the schema modules' source."""
    out: dict[str, dict[str, str]] = {}
    nodes = [n for m in SCHEMA_MODULES for n in ast.parse(inspect.getsource(m)).body]
    for node in nodes:
        if not isinstance(node, ast.ClassDef):
            continue
        docs: dict[str, str] = {}
        body = node.body
        for stmt, nxt in zip(body, [*body[1:], None], strict=True):
            if (
                isinstance(stmt, ast.AnnAssign)
                and isinstance(stmt.target, ast.Name)
                and isinstance(nxt, ast.Expr)
                and isinstance(nxt.value, ast.Constant)
                and isinstance(nxt.value.value, str)
            ):
                docs[stmt.target.id] = inspect.cleandoc(nxt.value.value)
        out[node.name] = docs
    return out


def field_docs() -> list[FieldDoc]:
    """Every leaf key of a recipe, in schema order."""
    docs = _attribute_docstrings()
    out: list[FieldDoc] = []

    def walk(cls: type, prefix: str, defaults: Any) -> None:
        for f in dataclasses.fields(cls):
            key = f"{prefix}{f.name}"
            value = getattr(defaults, f.name)
            if dataclasses.is_dataclass(value):
                walk(type(value), key + ".", value)
                continue
            doc = docs.get(cls.__name__, {}).get(f.name, "")
            out.append(FieldDoc(key, str(f.type), value, doc, key in derived))

    defaults = RecipeConfig()
    derived = set(defaults.derived_keys)
    for key in derived:  # show what the recipe itself sets: None = derived
        section, _, name = key.rpartition(".")
        node: Any = defaults
        for part in section.split("."):
            node = getattr(node, part)
        setattr(node, name, None)
    walk(RecipeConfig, "", defaults)
    return out


def format_field_docs(fields: list[FieldDoc] | None = None) -> str:
    """The `--help-config` text: one block per key."""
    lines = []
    for f in fields if fields is not None else field_docs():
        default = "derived from the geometry" if f.derived else repr(f.default)
        lines.append(f"{f.key} ({f.type}, default {default})")
        lines.extend(f"    {line}" for line in f.doc.splitlines() if f.doc)
    return "\n".join(lines)
