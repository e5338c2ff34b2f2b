"""Links from the host to devices. Each reads on its own thread and hands bytes to a callback, so a
slow consumer (a GUI, a disk) never stalls reading."""
