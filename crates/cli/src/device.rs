//! `--device`: where `siams train`, `eval` and `bench train` compute.
//!
//! `cpu` is burn's Flex backend, always built. The GPU devices need the `gpu` feature
//! (`cargo build --release -p siams-cli --features gpu`, which adds burn's wgpu and Vulkan
//! runtimes): `wgpu` (whatever adapter wgpu picks: Vulkan, Metal or DX12), `vulkan` (the
//! default Vulkan GPU) and `lavapipe` (Mesa's software Vulkan on the CPU, `apt-get install
//! mesa-vulkan-drivers`: slow, for testing the GPU path on a machine without one). A device is
//! tried with one small computation before a command uses it, so a missing adapter is a clear
//! error, not a panic deep in a run.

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

    /// The burn device (without autodiff), after one small computation on it succeeded.
    pub fn device(self) -> Result<Device> {
        let device = self.unchecked()?;
        if self != DeviceArg::Cpu {
            probe(self, &device)?;
        }
        Ok(device)
    }

    #[cfg(feature = "gpu")]
    fn unchecked(self) -> Result<Device> {
        use burn::tensor::DeviceKind;
        Ok(match self {
            DeviceArg::Cpu => Device::flex(),
            DeviceArg::Wgpu => Device::wgpu(DeviceKind::DefaultDevice),
            DeviceArg::Vulkan => Device::vulkan(DeviceKind::DefaultDevice),
            DeviceArg::Lavapipe => Device::vulkan(DeviceKind::Cpu),
        })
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
            Err(bad_input(format!(
                "--device {}: the device does not run ({message})",
                arg.name()
            )))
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

    #[test]
    fn the_probe_passes_on_the_cpu() {
        probe(DeviceArg::Cpu, &Device::flex()).unwrap();
    }
}
