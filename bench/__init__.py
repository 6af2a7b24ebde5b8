"""Benchmarks (bench/README.md): `python3 -m bench.sph_throughput`, `bench.lj42_throughput`,
`bench.valve_speed_error`, `bench.valve_scaling`, from the checkout's root."""
