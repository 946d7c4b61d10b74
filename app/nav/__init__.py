"""The nav service: one thread that owns the backend and the NavStack, and what it feeds.

HTTP and WebSocket handlers never touch the stack: they submit commands
(``app.nav.commands``) that the thread applies between ticks. Each tick's state is
serialised once (``app.nav.snapshot``) and handed to the registered sinks, such as the
WebSocket hub (``app.nav.hub``) and, later, the 3D view.
"""
