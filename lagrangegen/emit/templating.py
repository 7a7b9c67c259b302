"""The Jinja environment over the top-level `templates/` folder (shipped in the wheel as
`lagrangegen/templates`). Strict: an undefined variable in a template is an error, not blank."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from lagrangegen.emit import escape


def template_folder() -> Path:
    package = Path(__file__).resolve().parent.parent
    installed = package / "templates"  # inside an installed wheel
    return installed if installed.is_dir() else package.parent / "templates"  # a source checkout


@lru_cache(maxsize=1)
def environment():
    import jinja2  # here: the cache (lagrangegen.cache) reads template_folder without Jinja

    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(template_folder())),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )
    env.filters["pyrepr"] = repr
    env.filters["pytuple"] = lambda items: repr(tuple(items))
    env.filters["clause"] = escape.clause
    env.filters["capitalize_first"] = lambda text: text[:1].upper() + text[1:]  # a sentence of prose
    env.filters["docstring"] = escape.python_docstring
    env.filters["c_comment"] = escape.c_comment
    env.filters["latex_text"] = escape.latex_text
    env.filters["comment_text"] = escape.comment_text
    env.filters["terminal_text"] = escape.terminal_text
    return env


def render(template: str, **context) -> str:
    return environment().get_template(template).render(**context)
