"""The laws as firmware (docs/firmware.md): the controller FMUs' loops recorded and replayed
into the C library on the host and on an emulated Cortex-M4F board, the processor-in-the-
loop run, and the cost table."""
