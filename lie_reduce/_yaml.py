"""YAML reading that keeps line numbers and comments, so errors can name the line.

PyYAML's ``safe_load`` forgets where each value came from; we compose the node tree with the
safe loader (no Python tags, no code) and build plain data beside a map from field path to
line. Comments are not part of YAML's data model, so the text after ``#`` on a value's line
is read from the source (it carries a parameter's unit).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import yaml

from lie_reduce.errors import SpecError


@dataclass(frozen=True)
class LocatedYaml:
    """Plain data from a YAML document and where each part stood."""

    data: object
    lines: dict = field(default_factory=dict)      # path tuple -> 1-based line
    source_lines: tuple = ()

    def line(self, *path) -> int | None:
        """The line of the value at ``path`` (or of its nearest parent)."""
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return None

    def comment(self, *path) -> str | None:
        """Text after ``#`` on the line of ``path``, if any (outside quotes)."""
        number = self.lines.get(path)
        if number is None or number > len(self.source_lines):
            return None
        return _trailing_comment(self.source_lines[number - 1])


def load_located(text: str, file: str) -> LocatedYaml:
    """Parse ``text`` as one YAML document; a ``SpecError`` on any YAML problem."""
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            raise SpecError("the file is empty; a spec is a YAML mapping (see "
                            "derivations/README.md)", file=file)
        lines: dict = {}
        data = _build(node, (), loader, lines, file)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        what = (exc.problem or exc.context or "invalid YAML").strip()
        raise SpecError(f"invalid YAML: {what}", file=file,
                        line=mark.line + 1 if mark else None) from None
    except yaml.YAMLError as exc:
        raise SpecError(f"invalid YAML: {exc}".splitlines()[0], file=file) from None
    finally:
        loader.dispose()
    return LocatedYaml(data=data, lines=lines, source_lines=tuple(text.splitlines()))


_PLAIN_TAGS = {f"tag:yaml.org,2002:{t}" for t in ("str", "int", "float", "bool", "null",
                                                   "seq", "map")}


def _build(node, path, loader, lines, file):
    lines[path] = node.start_mark.line + 1
    if node.tag not in _PLAIN_TAGS:
        # a spec is plain data: no Python objects, timestamps, sets or binary blobs
        raise SpecError(f"invalid YAML: tag '{node.tag}' is not allowed in a spec", file=file,
                        line=node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        out = {}
        for key_node, value_node in node.value:
            key = loader.construct_object(key_node, deep=True)
            if not isinstance(key, (str, int, float)) or isinstance(key, bool):
                raise SpecError(f"a key must be a name, got {key!r}", file=file,
                                line=key_node.start_mark.line + 1)
            key = str(key)
            if key in out:
                raise SpecError(f"duplicate key '{key}'", file=file,
                                field=".".join(map(str, path + (key,))),
                                line=key_node.start_mark.line + 1)
            out[key] = _build(value_node, path + (key,), loader, lines, file)
            # a value on the next line still belongs to the key's line for comments
            lines[path + (key,)] = key_node.start_mark.line + 1
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_build(item, path + (i,), loader, lines, file)
                for i, item in enumerate(node.value)]
    return loader.construct_object(node, deep=True)


def _trailing_comment(line: str) -> str | None:
    quote = None
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (i == 0 or line[i - 1].isspace()):
            return line[i + 1:].strip() or None
    return None
