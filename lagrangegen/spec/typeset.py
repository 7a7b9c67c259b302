"""The `latex:` key of a description: how declared names are typeset (`lc1: "l_{c1}"`).

A name's LaTeX goes into documents people compile, so it is text of a small, safe kind: braces
balanced, `_` and `^` for indices, letters, digits, a few punctuation marks, and only the
control sequences listed here (Greek letters, accents, font changes, a few symbols). Nothing
that can read or write files, define macros or change catcodes (\\input, \\write, \\def,
\\catcode, ...) gets through, nor a lone backslash, `%`, `#`, `&`, `$` or `~`.
"""

from __future__ import annotations

import re

from lagrangegen.errors import Location, SpecError

GREEK = ("alpha", "beta", "gamma", "delta", "epsilon", "varepsilon", "zeta", "eta", "theta", "vartheta", "iota",
         "kappa", "lambda", "mu", "nu", "xi", "pi", "varpi", "rho", "varrho", "sigma", "varsigma", "tau", "upsilon",
         "phi", "varphi", "chi", "psi", "omega", "Gamma", "Delta", "Theta", "Lambda", "Xi", "Pi", "Sigma",
         "Upsilon", "Phi", "Psi", "Omega")
ALLOWED_COMMANDS = frozenset(GREEK + (
    "mathrm", "mathit", "mathbf", "mathsf", "mathtt", "mathcal", "boldsymbol", "text", "operatorname",
    "dot", "ddot", "hat", "bar", "tilde", "vec", "check", "breve", "acute", "grave", "overline", "underline",
    "prime", "ell", "hbar", "star", "ast", "circ", "bullet", "infty", "partial", "nabla", "cdot", "times",
    "perp", "parallel", "dagger", "sharp", "flat", ",", ";", "!", " ",
))
MAX_LENGTH = 200
_TOKEN = re.compile(r"\\([A-Za-z]+|[,;! ])|([A-Za-z0-9_^{}()\[\]'+\-*/=<>|.:, ])|(.)", re.DOTALL)


def checked_latex(text: str, where: Location, name: str) -> str:
    """The LaTeX of a declared name, or a located error saying what is not allowed."""
    what = f"latex: {name}"
    if not text.strip():
        raise SpecError(where, f"{what}: empty")
    if len(text) > MAX_LENGTH:
        raise SpecError(where, f"{what}: {len(text)} characters; the limit is {MAX_LENGTH}")
    depth = 0
    for match in _TOKEN.finditer(text):
        command, plain, other = match.groups()
        if command is not None and command not in ALLOWED_COMMANDS:
            raise SpecError(where, f"{what}: \\{command} is not allowed (only Greek letters, accents such as "
                                   "\\dot and \\hat, font changes such as \\mathrm, and a few symbols)")
        if other is not None:
            shown = "a backslash" if other == "\\" else repr(other)
            raise SpecError(where, f"{what}: {shown} is not allowed in a name's LaTeX")
        if plain == "{":
            depth += 1
        elif plain == "}":
            depth -= 1
            if depth < 0:
                raise SpecError(where, f"{what}: a '}}' closes no '{{'")
    if depth:
        raise SpecError(where, f"{what}: {depth} '{{' not closed")
    return text
