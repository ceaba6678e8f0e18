//! `--device`: where `siams train`, `eval` and `bench train` compute.
//!
//! `cpu` is burn's Flex backend, always built. The GPU devices need the `gpu` feature
//! (`cargo build --release -p siams-cli --features gpu`, which adds burn's wgpu runtime):
//! `wgpu` (whatever adapter and API wgpu picks: Vulkan, Metal or DX12), `vulkan` (the default
//! GPU, pinned to Vulkan) and `lavapipe` (Mesa's software Vulkan on the CPU, `apt-get install
//! mesa-vulkan-drivers`: slow, for testing the GPU path on a machine without one). Their
//! kernels are WGSL, which wgpu translates for the driver. The `gpu-spirv` feature adds burn's
//! Vulkan runtime, whose own SPIR-V compiler then serves every Vulkan adapter (burn's fastest
//! path on Vulkan GPUs; Mesa's lavapipe, 22.3 and 25.0 alike, crashes compiling its kernels).
//!
//! A device is tried with one small computation before a command uses it, in a child process
//! (`siams` running its hidden `probe-device` subcommand), so a missing adapter — or a driver
//! that crashes the process — is a clear error, not a panic or a segfault deep in a run.

use anyhow::Result;
use burn::tensor::Device;
use clap::ValueEnum;

use crate::output::bad_input;

/// A `--device` value.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum DeviceArg {
    /// burn's pure-Rust CPU backend (Flex).
    #[default]
    Cpu,
    /// wgpu's default adapter (needs the `gpu` feature).
    Wgpu,
    /// The default Vulkan GPU (needs the `gpu` feature).
    Vulkan,
    /// Mesa's software Vulkan, lavapipe (needs the `gpu` feature).
    Lavapipe,
}

impl DeviceArg {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            DeviceArg::Cpu => "cpu",
            DeviceArg::Wgpu => "wgpu",
            DeviceArg::Vulkan => "vulkan",
            DeviceArg::Lavapipe => "lavapipe",
        }
    }

    /// The burn device (without autodiff), after one small computation on it succeeded in a
    /// child process.
    pub fn device(self) -> Result<Device> {
        if self == DeviceArg::Cpu {
            return Ok(Device::flex());
        }
        match probe_in_child(self) {
            Some(probed) => probed.and_then(|()| self.unchecked()),
            // This executable cannot be started again (no `/proc`, say): the probe runs here.
            None => {
                let device = self.unchecked()?;
                probe(self, &device)?;
                Ok(device)
            }
        }
    }

    /// `siams probe-device NAME`: the child's side of [`DeviceArg::device`]. Runs the test
    /// computation here, in this process.
    pub fn probe_here(self) -> Result<()> {
        probe(self, &self.unchecked()?)
    }

    /// The device, initialised but not tried (wgpu's errors — no adapter, no API — are
    /// errors here; what a driver does with a kernel shows only when one runs).
    #[cfg(feature = "gpu")]
    fn unchecked(self) -> Result<Device> {
        use burn::tensor::DeviceKind;
        use burn::tensor::wgpu::WgpuBackend;
        let (kind, api) = match self {
            DeviceArg::Cpu => return Ok(Device::flex()),
            DeviceArg::Wgpu => (DeviceKind::DefaultDevice, WgpuBackend::Auto),
            DeviceArg::Vulkan => (DeviceKind::DefaultDevice, WgpuBackend::Vulkan),
            DeviceArg::Lavapipe => (DeviceKind::Cpu, WgpuBackend::Vulkan),
        };
        Device::wgpu_options()
            .device_kind(kind)
            .graphics_api(api)
            .init()
            .map_err(|err| does_not_run(self, format_args!(": {err}")))
    }

    #[cfg(not(feature = "gpu"))]
    fn unchecked(self) -> Result<Device> {
        match self {
            DeviceArg::Cpu => Ok(Device::flex()),
            other => Err(bad_input(format!(
                "--device {}: this siams was built without GPU support; build it with \
                 `cargo build --release -p siams-cli --features gpu`",
                other.name()
            ))),
        }
    }
}

/// The hidden subcommand the child runs.
pub const PROBE_SUBCOMMAND: &str = "probe-device";

/// Runs [`probe`] in a child process (this executable with [`PROBE_SUBCOMMAND`]), so that a
/// driver that kills its process takes only the child with it; `None` when the executable
/// cannot be started again.
fn probe_in_child(arg: DeviceArg) -> Option<Result<()>> {
    let output = std::env::current_exe()
        .and_then(|exe| {
            std::process::Command::new(exe)
                .args([PROBE_SUBCOMMAND, arg.name()])
                .stdin(std::process::Stdio::null())
                .output()
        })
        .ok()?;
    Some(if output.status.success() {
        Ok(())
    } else {
        Err(bad_input(failure_message(
            arg,
            &output.status,
            &output.stderr,
        )))
    })
}

/// What a failed child probe means, from how it ended and what it wrote on stderr.
fn failure_message(arg: DeviceArg, status: &std::process::ExitStatus, stderr: &[u8]) -> String {
    let stderr = String::from_utf8_lossy(stderr);
    // The child's own error line (a panic's report, if any, comes before it).
    let said = stderr
        .lines()
        .rev()
        .find_map(|line| line.strip_prefix("error: "));
    match (killed_by(status), said) {
        (Some(signal), _) => does_not_run_text(
            arg,
            format_args!(": its driver crashed a test computation (signal {signal})"),
        ),
        (None, Some(said)) => said.to_string(),
        (None, None) => does_not_run_text(
            arg,
            format_args!(
                ": the test computation failed ({status}): {}",
                stderr.trim()
            ),
        ),
    }
}

/// "--device NAME: the device does not run" and `why`: the one wording of every way a device
/// fails (the GPU test looks for it).
fn does_not_run_text(arg: DeviceArg, why: std::fmt::Arguments<'_>) -> String {
    format!("--device {}: the device does not run{why}", arg.name())
}

/// [`does_not_run_text`] as a bad-input error.
fn does_not_run(arg: DeviceArg, why: std::fmt::Arguments<'_>) -> anyhow::Error {
    bad_input(does_not_run_text(arg, why))
}

/// The signal that ended a process, where the platform has signals.
fn killed_by(status: &std::process::ExitStatus) -> Option<i32> {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        status.signal()
    }
    #[cfg(not(unix))]
    {
        let _ = status;
        None
    }
}

/// Runs a small matrix product with a gradient on `device`; a panic (no adapter, no driver)
/// becomes an error naming the device.
fn probe(arg: DeviceArg, device: &Device) -> Result<()> {
    let device = device.clone();
    let result = std::panic::catch_unwind(move || {
        use burn::tensor::Tensor;
        let d = device.autodiff();
        let a = Tensor::<2>::ones([8, 8], &d).require_grad();
        let grads = a.clone().matmul(a.clone()).sum().backward();
        // ∂ Σ(A·A) / ∂A = 16 everywhere for an 8×8 A of ones: 1,024 in all.
        a.grad(&grads)
            .and_then(|g| g.sum().into_data().try_to_vec::<f32>().ok())
            .and_then(|v| v.first().copied())
    });
    match result {
        Ok(Some(g)) if (g - 1024.0).abs() < 1e-3 => Ok(()),
        Ok(other) => Err(bad_input(format!(
            "--device {}: a test gradient gave {other:?} instead of 1024",
            arg.name()
        ))),
        Err(panic) => {
            let message = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "no message".into());
            Err(does_not_run(arg, format_args!(" ({message})")))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cpu_always_works_and_gpus_need_the_feature() {
        assert!(DeviceArg::Cpu.device().is_ok());
        #[cfg(not(feature = "gpu"))]
        for arg in [DeviceArg::Wgpu, DeviceArg::Vulkan, DeviceArg::Lavapipe] {
            let err = arg.device().unwrap_err().to_string();
            assert!(err.contains("--features gpu"), "{err}");
        }
    }

    #[cfg(unix)]
    #[test]
    fn a_crashed_or_failed_child_probe_says_the_device_does_not_run() {
        use std::os::unix::process::ExitStatusExt;
        let segfault = std::process::ExitStatus::from_raw(11);
        let message = failure_message(DeviceArg::Lavapipe, &segfault, b"");
        assert!(message.starts_with("--device lavapipe: the device does not run"));
        assert!(message.contains("signal 11"), "{message}");

        // Exit status 2 with the child's error line after a panic's report: that line.
        let refused = std::process::ExitStatus::from_raw(2 << 8);
        let stderr = b"thread 'main' panicked at wgpu.rs:1:1:\nno adapter\nerror: --device wgpu: \
            the device does not run (no adapter)\n";
        assert_eq!(
            failure_message(DeviceArg::Wgpu, &refused, stderr),
            "--device wgpu: the device does not run (no adapter)"
        );
        // No error line: the status and whatever the child wrote.
        let message = failure_message(DeviceArg::Vulkan, &refused, b"oops\n");
        assert!(
            message.contains("exit status: 2") && message.ends_with("oops"),
            "{message}"
        );
    }

    #[test]
    fn the_probe_passes_on_the_cpu() {
        probe(DeviceArg::Cpu, &Device::flex()).unwrap();
    }
}
