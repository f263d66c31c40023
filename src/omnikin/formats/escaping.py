r"""Text from files and users inside generated code and data files: one function per place.

A robot's name, a joint name or a file name can hold anything a ``str`` holds.  Written into a
comment or a string literal of a generated file as it is, it could end the comment and become
code: ``javac`` turns the six characters ``\u000a`` into a newline *before* it reads comments, so
a name ``x\u000a static { … }`` in a ``//`` comment of exported Java is a static initialiser.
Each function here gives text that stays inside its comment or literal in its language,
whatever the input, and keeps every printable character readable:

=====================  ==========================================================================
:func:`java_comment`   inside ``// …`` or ``/* … */``: every ``\`` doubled (no ``\uXXXX`` is ever
                       a Unicode escape), control and other non-printable characters written as
                       ``\\uXXXX`` text, ``*/`` broken up
:func:`java_string`    a Java string literal (with its quotes) that holds exactly the text
:func:`python_comment` inside ``# …``: non-printable characters escaped (no newline)
:func:`python_string`  a Python string literal (``repr``) that holds exactly the text
:func:`yaml_comment`   inside ``# …`` of YAML (ros2 parameter files, robot files)
:func:`yaml_string`    a double-quoted YAML scalar that reads back as exactly the text
:func:`xml_attribute`  a quoted XML attribute value (MuJoCo models): only printable characters
:func:`c_comment`      inside ``/* … */`` or ``// …`` of C and C++ (``export c``, the Arduino
                       sketch): printable ASCII, no ``*/``, ``/*``, ``\`` or trigraph ``??``
=====================  ==========================================================================

JSON output needs nothing here: :func:`omnikin.files.json_text` escapes every string
(``ensure_ascii``).

>>> print(java_comment(r"bot\u000a static { run(); }"))
bot\\u000a static { run(); }
>>> print(java_string('say "hi"\n'))
"say \"hi\"\n"
>>> yaml_string("a\x1bb")
'"a\\x1bb"'
"""

from __future__ import annotations

from .._checks import printable

__all__ = [
    "java_comment",
    "java_string",
    "python_comment",
    "python_string",
    "yaml_comment",
    "yaml_string",
    "xml_attribute",
    "c_comment",
]


def _text(value) -> str:
    return value if isinstance(value, str) else str(value)


def java_comment(text) -> str:
    r"""``text`` made safe inside a Java comment (``//`` or ``/* */``): ``\`` → ``\\`` (so javac
    never reads a ``\u`` escape), each non-printable character as the text ``\\uXXXX`` (line
    breaks, U+2028/2029, terminal escapes), ``*/`` as ``* /``.

    >>> java_comment("W1\nW2 */ x")
    'W1\\\\u000aW2 * / x'
    """
    out = []
    for c in _text(text):
        if c == "\\":
            out.append("\\\\")
        elif c.isprintable():
            out.append(c)
        else:
            out.append(f"\\\\u{ord(c):04x}")
    return "".join(out).replace("*/", "* /")


_JAVA_ESCAPES = {
    "\\": "\\\\",
    '"': '\\"',
    "\n": "\\n",
    "\r": "\\r",
    "\t": "\\t",
    "\b": "\\b",
    "\f": "\\f",
}


def java_string(text) -> str:
    r"""A Java string literal, quotes included, whose value is exactly ``text``: ``\`` and ``"``
    escaped (so no ``\u`` of the text is read by javac), control characters as ``\n``, ``\t`` or
    octal escapes, other non-printable characters as Unicode escapes (UTF-16 units).

    >>> print(java_string("a\\u0022b"))
    "a\\u0022b"
    """
    out = ['"']
    for c in _text(text):
        if c in _JAVA_ESCAPES:
            out.append(_JAVA_ESCAPES[c])
        elif c.isprintable():
            out.append(c)
        elif ord(c) < 0x100:
            out.append(f"\\{ord(c):03o}")
        else:
            units = c.encode("utf-16-be", "surrogatepass")
            out.extend(
                f"\\u{int.from_bytes(units[i : i + 2], 'big'):04x}" for i in range(0, len(units), 2)
            )
    out.append('"')
    return "".join(out)


def python_comment(text) -> str:
    r"""``text`` made safe inside a Python ``#`` comment: non-printable characters (newlines
    included) escaped as ``\n``, ``\x1b``, ``\u2028``.

    >>> python_comment("a\nimport os")
    'a\\nimport os'
    """
    return printable(_text(text))


def python_string(text) -> str:
    r"""A Python string literal whose value is exactly ``text`` (``repr``: non-printable
    characters escaped, lone surrogates too, so the file is always valid UTF-8).

    >>> python_string("it's\n")
    '"it\'s\\n"'
    """
    return repr(_text(text))


def yaml_comment(text) -> str:
    r"""``text`` made safe inside a YAML ``#`` comment: non-printable characters escaped (a
    newline would start a line of data).

    >>> yaml_comment("from a\nb: 1")
    'from a\\nb: 1'
    """
    return printable(_text(text))


def yaml_string(text) -> str:
    r"""A double-quoted YAML scalar that reads back (PyYAML, yaml-cpp) as exactly ``text``:
    ``\`` and ``"`` escaped, non-printable characters as ``\xXX``, ``\uXXXX`` or ``\UXXXXXXXX``;
    printable characters, non-ASCII ones included, written as they are.  A lone surrogate (no
    character, and no YAML file can hold one) becomes U+FFFD.

    >>> yaml_string('tab\there "q"')
    '"tab\\x09here \\"q\\""'
    """
    out = ['"']
    for c in _text(text):
        if c in '\\"':
            out.append("\\" + c)
        elif c.isprintable():
            out.append(c)
        elif ord(c) < 0x100:
            out.append(f"\\x{ord(c):02x}")
        elif 0xD800 <= ord(c) < 0xE000:
            out.append("\ufffd")
        elif ord(c) < 0x10000:
            out.append(f"\\u{ord(c):04x}")
        else:
            out.append(f"\\U{ord(c):08x}")
    out.append('"')
    return "".join(out)


def xml_attribute(text) -> str:
    r"""A quoted XML attribute value for ``text``: non-printable characters (which XML 1.0 does
    not allow, or would normalise: newlines, ESC, NUL) written as ``\x1b``-style text first,
    then ``&``, ``<``, ``>`` and quotes escaped.

    >>> xml_attribute('a"<b>\x1b')
    '\'a"&lt;b&gt;\\x1b\''
    """
    from xml.sax.saxutils import quoteattr

    return quoteattr(printable(_text(text)))


def c_comment(text, limit: int = 80) -> str:
    r"""``text`` (its first ``limit`` characters) made safe inside a C or C++ comment, block or
    line: printable ASCII only (anything else becomes ``?``), ``\`` as ``/`` (a backslash ends
    a ``//`` comment's line into the next), then every ``??`` (a trigraph's start), ``*/`` and
    ``/*`` broken up until none is left — in that order, so that no replacement can make one.

    >>> c_comment("x *\\ int evil; ???/")
    'x * / int evil; ? ? ?/'
    """
    clean = "".join(ch if 32 <= ord(ch) < 127 else "?" for ch in _text(text)[:limit])
    clean = clean.replace("\\", "/")
    while "??" in clean or "*/" in clean or "/*" in clean:
        clean = clean.replace("??", "? ?").replace("*/", "* /").replace("/*", "/ *")
    return clean
