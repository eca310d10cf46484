"""YAML as engineers write it, and nothing more: PyYAML's safe loader with YAML 1.2's floats (so
that ``1.5e9`` and ``1.5E9`` are numbers; YAML 1.1, PyYAML's default, reads a float without a
point or with an unsigned exponent as a string), a key given twice refused (the last would win
silently), no aliases (``*name``: an alias tree expands a small file into gigabytes), a nesting
depth and a size limit, and one message naming the file and the line for anything malformed."""
from __future__ import annotations

import re

from .errors import InputError

YAML_LIMIT = 2 ** 20      # bytes of a platform or sweep file (1 MiB: a thousand times what one needs)
DEPTH_LIMIT = 32          # nesting of mappings and lists
MAX_DIGITS = 308          # digits of an integer (a seed, a count or a number of units needs far fewer; a
                          # double's range ends at 309)


class _Refused(Exception):
    """A construct the loader refuses, with its line."""

    def __init__(self, message, mark):
        super().__init__(message)
        self.mark = mark


def _loader():
    import yaml

    class Loader(yaml.SafeLoader):
        """SafeLoader with YAML 1.2 core-schema floats, no aliases, no duplicate keys, a depth limit."""

        def compose_node(self, parent, index):
            if self.check_event(yaml.AliasEvent):
                raise _Refused("an alias (*name) is not allowed here: write the value out", self.peek_event().start_mark)
            self._depth = getattr(self, "_depth", 0) + 1
            try:
                if self._depth > DEPTH_LIMIT:
                    raise _Refused(f"nested deeper than {DEPTH_LIMIT} levels", self.peek_event().start_mark)
                return super().compose_node(parent, index)
            finally:
                self._depth -= 1

        def construct_mapping(self, node, deep=False):
            seen = {}
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=True)
                try:
                    hash(key)
                except TypeError:
                    raise _Refused(f"a key must be a name, got {key!r}", key_node.start_mark) from None
                if key in seen:
                    raise _Refused(f"key {key!r} is given twice (lines {seen[key] + 1} and {key_node.start_mark.line + 1}); "
                                   "give it once", key_node.start_mark)
                seen[key] = key_node.start_mark.line
            return super().construct_mapping(node, deep=deep)

    float_re = re.compile(r"""^(?:[-+]?(?:\.\d[\d_]*(?:[eE][-+]?\d+)?|\d[\d_]*(?:\.[\d_]*(?:[eE][-+]?\d+)?|[eE][-+]?\d+))
                              |[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$""", re.X)
    resolvers = {k: [r for r in v if r[0] != "tag:yaml.org,2002:float"] for k, v in Loader.yaml_implicit_resolvers.items()}
    Loader.yaml_implicit_resolvers = resolvers
    Loader.add_implicit_resolver("tag:yaml.org,2002:float", float_re, list("-+0123456789."))
    # integers as YAML 1.2's core schema has them: decimal digits (017 is 17; no octal, no 2:30 base 60)
    resolvers = {k: [r for r in v if r[0] != "tag:yaml.org,2002:int"] for k, v in Loader.yaml_implicit_resolvers.items()}
    Loader.yaml_implicit_resolvers = resolvers
    Loader.add_implicit_resolver("tag:yaml.org,2002:int", re.compile(r"^[-+]?[0-9]+$"), list("-+0123456789"))
    def shown(node):
        return f"{node.value:.40}{'...' if len(node.value) > 40 else ''}" if node.value else "''"

    def integer(loader, node):
        digits = loader.construct_scalar(node)
        n = len(digits.lstrip("+-"))
        if n > MAX_DIGITS:      # Python's int refuses past 4300 digits, with a ValueError
            raise _Refused(f"an integer of {n} digits: more than the {MAX_DIGITS} any value here needs", node.start_mark)
        try:
            return int(digits, 10)
        except ValueError:      # an explicit !!int tag on what is no integer
            raise _Refused(f"{shown(node)}: tagged an integer (!!int), but not one", node.start_mark) from None
    Loader.add_constructor("tag:yaml.org,2002:int", integer)

    def real(loader, node):
        try:
            value = loader.construct_yaml_float(node)
        except (ValueError, IndexError):    # an explicit !!float tag on what is no number
            raise _Refused(f"{shown(node)}: tagged a number (!!float), but not one", node.start_mark) from None
        if ":" in node.value:               # PyYAML's base 60 (1:30 is 90), which YAML 1.2 dropped
            raise _Refused(f"{shown(node)}: a number in base 60; write it in decimals", node.start_mark)
        if value in (float("inf"), float("-inf")) and "inf" not in node.value.lower():    # 1e400, or 5000 digits
            raise _Refused(f"{shown(node)}: a number past a double's range (magnitude at most 1.8e308)", node.start_mark)
        if value == 0 and re.search(r"[1-9]", node.value.lower().split("e")[0]):           # 1e-400
            raise _Refused(f"{shown(node)}: a number too small for a double (magnitude at least 5e-324, or 0)",
                           node.start_mark)
        return value
    Loader.add_constructor("tag:yaml.org,2002:float", real)
    for first in "-+0123456789":      # digits alone are an integer, not a float
        items = Loader.yaml_implicit_resolvers.get(first, [])
        items.sort(key=lambda r: 0 if r[0] == "tag:yaml.org,2002:int" else 1)
    Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                           lambda loader, node: loader.construct_mapping(node))
    return Loader


def load_text(text: str, source: str):
    """The data of a YAML text (``source`` names it in errors)."""
    import yaml
    if len(text) > YAML_LIMIT:
        raise InputError(f"{source}: is {len(text) / 2 ** 20:.3g} MiB of YAML, more than the {YAML_LIMIT / 2 ** 20:g} MiB "
                         "such a file may be")
    try:
        return yaml.load(text, Loader=_loader())
    except _Refused as exc:
        raise InputError(f"{source}, line {exc.mark.line + 1}: {exc}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None)
        if problem and "another document" in problem:      # valid YAML, but a file holds one mapping
            raise InputError(f"{source}: a second YAML document (---){where}: one document a file") from None
        raise InputError(f"{source}: malformed YAML{where}" + (f" ({problem})" if problem else "")) from None
    except RecursionError:
        raise InputError(f"{source}: nested too deeply to read") from None


def load_file(path, what: str):
    """The data of a YAML file; ``what`` names it in errors ("platform file", "sweep file")."""
    from .files import read_text
    text = read_text(path, what, YAML_LIMIT)          # checks that path is one first
    return load_text(text, f"{what} {path}")
