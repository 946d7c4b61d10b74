"""The viser 3D view of the nav stack (its own port), started by the app's lifespan.

``ViserView(service, ViewerOptions(...))`` is a tick sink: ``start()``, add it to the nav
service with ``service.add_sink(view)``, ``stop()`` on shutdown. See ``app.viewer.view``.
"""

from app.viewer.view import LAYERS, ViewerOptions, ViserView

__all__ = ["LAYERS", "ViewerOptions", "ViserView"]
