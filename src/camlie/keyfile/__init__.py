"""camlie's keyframe files (YAML or JSON): from text to checked :class:`~camlie.keyframes.Keyframes`.

One module per step, in the order a file takes them (:mod:`camlie.readers.keys` runs them, for
``camlie.read_keyframes`` and the CLI):

- :mod:`~camlie.keyfile.parse`: the text to a document (YAML or JSON), refusing alias bombs and
  documents nested too deeply, syntax errors with their line and column; plain YAML (one flow
  collection a key) through the fast path :mod:`~camlie.keyfile.flow` (read as JSON), the rest
  through PyYAML;
- :mod:`~camlie.keyfile.validate`: the document checked against the schema, through the fast path
  :mod:`~camlie.keyfile.plain` (no pydantic, for start-up time) when it is plainly valid, else the
  pydantic models of :mod:`~camlie.keyfile.schema` (the format's one definition, printed by
  ``camlie schema``), whose errors become camlie's messages;
- :mod:`~camlie.keyfile.document`: the validated document to ``Keyframes``, each key's pose checked
  once; :mod:`~camlie.keyfile.mistakes` warns of likely mistakes (degrees read as radians, ...).

Reading the file's bytes (the size limit, standard input, UTF-8) is :mod:`camlie.sources`', shared
with the readers of other formats. Nothing here is imported with the package: ``import
camlie.keyfile.plain`` does not load pydantic.
"""
