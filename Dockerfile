# Etiquette server: the nav loop on the simulator, the API under /api, the console at /.
#   docker build -t etiquette .
#   docker run -p 8000:8000 -e ETIQUETTE_OPERATOR_TOKEN=$(openssl rand -hex 24) \
#       -v etiquette-data:/data etiquette
# PostgreSQL instead of the SQLite file in /data: -e DATABASE_URL=postgresql://user:pw@host/db
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    ETIQUETTE_ENVIRONMENT=production \
    ETIQUETTE_DATA_DIR=/data

# OpenCV (headless) still links against glib
RUN apt-get update \
    && apt-get install -y --no-install-recommends libglib2.0-0 \
    && rm -rf /var/lib/apt/lists/*

# torch first, pinned to the CPU build, so the project's "torch" range never pulls CUDA
RUN pip install torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu

WORKDIR /app
COPY . /app
# editable: the server finds alembic.ini, migrations/ and web/ beside app/
RUN pip install -e ".[postgres]" \
    && useradd --create-home --uid 1000 etiquette \
    && mkdir -p /data && chown etiquette:etiquette /data

USER etiquette
VOLUME ["/data"]
EXPOSE 8000 8080
HEALTHCHECK --interval=30s --timeout=5s --start-period=60s \
    CMD python -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=4)"

# The operator token comes from the environment (ETIQUETTE_OPERATOR_TOKEN); without one
# the server refuses to listen on 0.0.0.0.
CMD ["sh", "-c", "alembic upgrade head && exec etiquette serve --host 0.0.0.0 --port 8000"]
