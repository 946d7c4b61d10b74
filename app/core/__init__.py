"""Server core: settings, security helpers and the database engine."""
