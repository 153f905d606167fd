"""YAML from users (scenario files, ``--set`` values, sweep files), bounded before it is built.

An alias repeats the node its anchor names, so nine anchors of nine aliases each (a
"billion laughs") expand a short text into 9⁹ values. PyYAML builds them cheaply, as
shared objects, but validating or printing them takes minutes and gigabytes. The text
is therefore composed first and its expanded size counted, aliases included, before any
Python object is built: more than :data:`MAX_VALUES` values, or an alias inside its own
anchor, is refused.
"""

from __future__ import annotations

from typing import Any

import yaml

from aeroswarm.errors import ConfigError

MAX_VALUES = 100_000  # scalars, lists and mappings in one document, aliases expanded


def load_yaml(text: str, source: str) -> Any:
    """``yaml.safe_load(text)``, but a ConfigError naming ``source`` if the text expands to
    more than :data:`MAX_VALUES` values (invalid YAML raises ``yaml.YAMLError``)."""
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _check_size(node, source)
        return loader.construct_document(node)
    except RecursionError:
        raise ConfigError(f"{source}: YAML nested too deeply") from None
    finally:
        loader.dispose()


def _check_size(root: yaml.Node, source: str) -> None:
    """Refuse a node graph that expands to more than MAX_VALUES nodes, or to a cycle."""
    sizes: dict[int, int | None] = {}  # id(node) → expanded size; None while counting it

    def size(node: yaml.Node) -> int:
        key = id(node)
        if key in sizes:
            known = sizes[key]
            if known is None:
                raise ConfigError(f"{source}: a YAML alias refers to its own anchor")
            return known
        sizes[key] = None
        children: list[yaml.Node] = []
        if isinstance(node, yaml.SequenceNode):
            children = node.value
        elif isinstance(node, yaml.MappingNode):
            children = [part for pair in node.value for part in pair]
        total = 1
        for child in children:
            total += size(child)
            if total > MAX_VALUES:
                raise ConfigError(
                    f"{source}: the YAML expands to more than {MAX_VALUES:,} values "
                    "(an anchor repeated by aliases?); write the values out"
                )
        sizes[key] = total
        return total

    size(root)
