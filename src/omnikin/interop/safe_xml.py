"""XML parsing for robot description files (URDF, xacro) with no DTD and no entities.

A DOCTYPE, an entity declaration or an external entity reference is refused before anything is
built, so nothing expands ("billion laughs") and nothing outside the document is read; a document
of more than ``max_elements`` elements is refused while it is being scanned.

>>> parse_xml('<robot name="r"><link name="a"/></robot>', "<urdf>").tag
'robot'
>>> parse_xml('<!DOCTYPE r [<!ENTITY a "x">]><robot/>', "<urdf>")
Traceback (most recent call last):
...
omnikin.errors.ConfigError: <urdf>: DOCTYPE and ENTITY declarations are not accepted (a URDF file needs none; entities can expand without bound)
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from xml.parsers import expat

from ..errors import ConfigError

__all__ = ["MAX_XML_ELEMENTS", "parse_xml"]

#: Most XML elements accepted in one document.
MAX_XML_ELEMENTS = 200_000


class _Refused(Exception):
    pass


def _refuse(what: str):
    def handler(*_args):
        raise _Refused(what)

    return handler


def parse_xml(text: str, source: str, max_elements: int = MAX_XML_ELEMENTS) -> ET.Element:
    """The root element of ``text``; DOCTYPE, ENTITY and external entities are refused (no entity
    expansion of any kind), as is a document of more than ``max_elements`` elements.

    Raises
    ------
    ConfigError
        Naming ``source`` and what was refused, or where the XML is not well-formed.
    """
    if "<!DOCTYPE" in text or "<!ENTITY" in text:
        raise ConfigError(
            f"{source}: DOCTYPE and ENTITY declarations are not accepted (a URDF "
            f"file needs none; entities can expand without bound)"
        )
    # a first pass with expat's own handlers catches what a text search could miss
    checker = expat.ParserCreate()
    count = [0]

    def start(_name, _attrs):
        count[0] += 1
        if count[0] > max_elements:
            raise _Refused(f"more than {max_elements} elements")

    checker.StartElementHandler = start
    checker.StartDoctypeDeclHandler = _refuse("a DOCTYPE declaration")
    checker.EntityDeclHandler = _refuse("an ENTITY declaration")
    checker.ExternalEntityRefHandler = _refuse("an external entity")
    checker.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    try:
        checker.Parse(text, True)
    except _Refused as exc:
        raise ConfigError(f"{source}: {exc} is not accepted") from None
    except expat.ExpatError as exc:
        raise ConfigError(
            f"{source}: not well-formed XML (line {exc.lineno}, column "
            f"{exc.offset + 1}): {expat.ErrorString(exc.code)}"
        ) from None
    try:
        return ET.fromstring(text)
    except ET.ParseError as exc:  # e.g. an unbound namespace prefix (expat alone accepts it)
        line, column = exc.position
        raise ConfigError(
            f"{source}: not well-formed XML (line {line}, column {column + 1}): "
            f"{str(exc).split(':')[0]}"
        ) from None
