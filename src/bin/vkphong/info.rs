//! `vkphong info`: the Vulkan instance, every device, and the one a command would use.

use serde::Serialize;

use vkphong::vulkan::device::{self, DeviceInfo};
use vkphong::vulkan::instance;

use crate::args::InfoArgs;

/// What `vkphong info` reports, as text or (`--json`) as JSON.
#[derive(Serialize)]
struct Report {
    instance_version: String,
    /// How build.rs got shaderc's glslang.
    shaderc_build: &'static str,
    portability_enumeration: bool,
    devices: Vec<Device>,
    /// The device a command would use; `None` while it is not picked yet.
    would_use: Option<String>,
}

#[derive(Serialize)]
struct Device {
    name: String,
    #[serde(rename = "type")]
    device_type: &'static str,
    api_version: String,
    driver: String,
    max_image_dimension_2d: u32,
    max_push_constants_size: u32,
    timestamp_period_ns: f32,
    portability_subset: bool,
    unsupported: Option<String>,
}

impl Device {
    fn new(info: &DeviceInfo) -> Self {
        Self {
            name: info.name.clone(),
            device_type: info.type_name(),
            api_version: instance::version_string(info.api_version),
            driver: info.driver.clone(),
            max_image_dimension_2d: info.max_image_dimension_2d,
            max_push_constants_size: info.max_push_constants_size,
            timestamp_period_ns: info.timestamp_period,
            portability_subset: info.portability_subset,
            unsupported: info.unsupported.clone(),
        }
    }
}

pub fn run(args: InfoArgs) -> anyhow::Result<()> {
    let options = args.device.options();
    let vulkan = instance::Instance::new(&instance::InstanceOptions {
        validation: options.validation,
        ..Default::default()
    })?;
    let gathered = gather(&vulkan);
    vulkan.destroy();
    let (mut report, devices) = gathered?;
    match device::pick_physical_device(&devices, options.device.as_deref()) {
        Ok(chosen) => report.would_use = Some(chosen.name),
        Err(error) => {
            // The devices that exist, before the error that names none of them.
            if !args.json {
                print_text(&report);
            }
            return Err(error.into());
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_text(&report);
    }
    Ok(())
}

fn gather(vulkan: &instance::Instance) -> vkphong::Result<(Report, Vec<DeviceInfo>)> {
    let devices = device::enumerate(&vulkan.instance)?;
    let report = Report {
        instance_version: instance::instance_version(&vulkan.entry)?,
        shaderc_build: env!("VKPHONG_SHADERC_BUILD"),
        portability_enumeration: vulkan.portability_enumeration(),
        devices: devices.iter().map(Device::new).collect(),
        would_use: None,
    };
    Ok((report, devices))
}

fn print_text(report: &Report) {
    println!("Vulkan instance version: {}", report.instance_version);
    println!("shaders at build time: {}", report.shaderc_build);
    println!(
        "portability enumeration: {}",
        if report.portability_enumeration {
            "on (VK_KHR_portability_enumeration: portability drivers such as MoltenVK are listed too)"
        } else {
            "off (the loader does not offer VK_KHR_portability_enumeration)"
        }
    );
    for (index, d) in report.devices.iter().enumerate() {
        println!("device {index}: {}", d.name);
        println!("  type:                 {}", d.device_type);
        println!("  api version:          {}", d.api_version);
        println!("  driver:               {}", d.driver);
        println!("  maxImageDimension2D:  {}", d.max_image_dimension_2d);
        println!("  maxPushConstantsSize: {}", d.max_push_constants_size);
        println!("  timestampPeriod:      {} ns", d.timestamp_period_ns);
        println!(
            "  portability subset:   {}",
            if d.portability_subset {
                "yes (enabled on the device)"
            } else {
                "no"
            }
        );
        if let Some(reason) = &d.unsupported {
            println!("  unsupported:          {reason}");
        }
    }
    if let Some(name) = &report.would_use {
        println!("would use: {name}");
    }
}
