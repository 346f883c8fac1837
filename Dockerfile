# sprag-atlas in a container:
#   docker build -t sprag-atlas .
#   docker run --rm -v "$PWD:/data" -w /data sprag-atlas sweep /opt/sprag-atlas/sweeps/example_1d.toml -o example_1d.nc
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    MPLCONFIGDIR=/home/app/.cache/matplotlib

RUN useradd --create-home --uid 1000 app

WORKDIR /opt/sprag-atlas
COPY pyproject.toml README.md ./
COPY sprag_atlas ./sprag_atlas
COPY sweeps ./sweeps
RUN pip install . && rm -rf build

USER app
# Compile the kernels once at build time (cached in the user's ~/.cache/sprag-atlas/numba,
# not in the installed package), so that the first sweep in a container does not pay for it.
RUN cd /tmp \
 && sprag-atlas sweep --model 1d --eps=-1:1:5 --sigma 0.1,1 --beta=-1,0 \
      --vars regime,growth_rate,frequency,eigenvalues,normal_force_ratio -o /tmp/w1.nc --no-progress \
 && sprag-atlas sweep --model 2d --eps=-1:4:5 --sigma 0.1,1 --beta=-1,0 \
      --vars regime,growth_rate,frequency,eigenvalues,normal_force_ratio -o /tmp/w2.nc --no-progress \
 && sprag-atlas sweep --model static --eps=-1:1:5 --mu0 0.5,1 -o /tmp/w0.nc --no-progress \
 && rm -f /tmp/w*.nc

WORKDIR /home/app
ENTRYPOINT ["sprag-atlas"]
CMD ["--help"]
