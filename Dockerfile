# MPC Studio: the web app on port 8501, the run store on a volume.
#   docker build -t mpc-studio .
#   docker run -p 8501:8501 -v mpc-studio-data:/data mpc-studio
FROM python:3.11-slim

# gcc builds the sample emulator FMU from its C source on first use.
RUN apt-get update \
    && apt-get install -y --no-install-recommends gcc libc6-dev \
    && rm -rf /var/lib/apt/lists/*

WORKDIR /opt/mpc-studio
COPY pyproject.toml README.md ./
COPY core ./core
COPY app ./app
COPY sample_data ./sample_data
# Editable, so the code finds sample_data/ beside it.
RUN pip install --no-cache-dir -e . && python sample_data/emulator/build.py

ENV MPC_STUDIO_DB=/data/store.duckdb \
    STREAMLIT_SERVER_ADDRESS=0.0.0.0
VOLUME ["/data"]
EXPOSE 8501
HEALTHCHECK CMD python -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8501/_stcore/health')"
CMD ["mpc-studio", "app", "--headless", "--port", "8501"]
