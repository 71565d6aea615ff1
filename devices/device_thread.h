#pragma once
// A backend's own device thread (USB transfers, hidraw reads) runs beside the haptic
// thread and feeds it: when the haptic thread runs SCHED_FIFO, a device thread left at
// the default scheduling waits behind every other process on a loaded machine, and the
// probe times out though the device is fine. Setup time, on the device thread itself.
namespace microsim {

// Raises the calling thread to SCHED_FIFO at fifo_priority (1..99); 0 or less leaves it
// as it is. Returns whether the thread now runs at that priority (false where the
// system refuses it: no CAP_SYS_NICE, no RLIMIT_RTPRIO). Never throws, never blocks.
bool raiseDeviceThread(int fifo_priority) noexcept;

}  // namespace microsim
