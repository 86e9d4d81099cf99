# Flotilla image: the three executables and deploy/configs on Debian 12, run as a non-root
# user. Build from the repository root:
#   docker build -f deploy/Dockerfile -t flotilla:latest .
FROM debian:12 AS build
WORKDIR /src
COPY . .
# deploy/run.sh setup installs every package the build and the processes need (apt-get).
RUN deploy/run.sh setup && BUILD_DIR=/src/build deploy/run.sh build

FROM debian:12
COPY --from=build /src/deploy/run.sh /tmp/run.sh
# The runtime needs the same shared libraries (LibTorch, OpenBLAS, Cyclone, Protobuf).
RUN /tmp/run.sh setup && rm -rf /var/lib/apt/lists/* /tmp/run.sh
COPY --from=build /src/build/bin/flotilla /src/build/bin/flotilla-learner \
     /src/build/bin/flotilla-actor /opt/flotilla/bin/
COPY --from=build /src/deploy/configs /opt/flotilla/deploy/configs
RUN useradd --system --uid 10001 --home-dir /var/lib/flotilla --create-home flotilla
USER flotilla
WORKDIR /var/lib/flotilla
ENV PATH=/opt/flotilla/bin:$PATH
ENTRYPOINT []
CMD ["flotilla", "--help"]
