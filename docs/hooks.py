"""mkdocs hook: the site's version and repository link, read from the installed package.

``icropt/_version.py`` is the one place that holds the version (``pyproject.toml``
reads it, ``[tool.setuptools.dynamic]``) and ``pyproject.toml`` the repository URL
(``[project.urls] Repository``); the installed distribution's metadata carries
both, and this hook copies them into the site's configuration, so that
``mkdocs.yml`` repeats neither. It runs on every
``mkdocs build`` (see ``hooks:`` in ``mkdocs.yml``).
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, metadata
from urllib.parse import urlparse


def project_urls(name: str = "icropt") -> dict[str, str]:
    """``[project.urls]`` of the installed distribution, by label."""
    try:
        entries = metadata(name).get_all("Project-URL") or []
    except PackageNotFoundError:
        return {}
    return dict(tuple(part.strip() for part in e.split(",", 1)) for e in entries if "," in e)


def on_config(config, **kwargs):
    """Set ``repo_url``, ``repo_name``, ``extra.version`` and the footer line."""
    from icropt import __version__

    url = project_urls().get("Repository")
    if url and not config.get("repo_url"):
        config["repo_url"] = url
        config["repo_name"] = urlparse(url).path.strip("/")
    config["extra"]["icropt_version"] = __version__
    config["copyright"] = f"icropt {__version__}, BSD 3-Clause license"
    return config
