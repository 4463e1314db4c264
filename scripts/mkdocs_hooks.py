"""MkDocs hook: the Reference pages, generated from the code on every build."""

from pathlib import Path
import sys

from mkdocs.structure.files import File, Files

sys.path.insert(0, str(Path(__file__).resolve().parent))
import gen_reference  # noqa: E402


def on_files(files: Files, config) -> Files:
    """Add the generated pages (replacing any copy written into docs/reference/ by hand)."""
    for rel, text in gen_reference.pages().items():
        old = files.get_file_from_path(rel)
        if old is not None:
            files.remove(old)
        files.append(File.generated(config, rel, content=text))
    return files
