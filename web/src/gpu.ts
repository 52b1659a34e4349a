// One place that sets WebGPU up and reports every way it can fail on the page:
// no navigator.gpu, no adapter, no device, a lost device, uncaptured validation errors.

export interface Gpu {
  device: GPUDevice;
  context: GPUCanvasContext;
  format: GPUTextureFormat;
  adapterInfo: string;
}

export async function initGpu(canvas: HTMLCanvasElement, onFatal: (why: string) => void): Promise<Gpu> {
  if (!('gpu' in navigator) || !navigator.gpu) throw new Error('navigator.gpu is missing: this browser has no WebGPU (or it is disabled).');
  const adapter = await navigator.gpu.requestAdapter({ powerPreference: 'high-performance' });
  if (!adapter) throw new Error('requestAdapter() found no GPU adapter (blocklisted driver, or no GPU and no software fallback).');
  const device = await adapter.requestDevice();
  device.lost.then((info) => {
    if (info.reason !== 'destroyed') onFatal(`The GPU device was lost (${info.reason}): ${info.message}. Reload the page to try again.`);
  });
  device.addEventListener('uncapturederror', (e) => {
    const err = (e as GPUUncapturedErrorEvent).error;
    console.error('WebGPU error:', err.message);
    onFatal(`A WebGPU error stopped rendering: ${err.message}`);
  });
  const context = canvas.getContext('webgpu');
  if (!context) throw new Error('canvas.getContext("webgpu") returned null.');
  // rgba8unorm (always allowed for canvases) so the tone-mapped rgba8 image copies straight in.
  const format: GPUTextureFormat = 'rgba8unorm';
  context.configure({ device, format, alphaMode: 'opaque', usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_DST });
  const info = adapter.info;
  return { device, context, format, adapterInfo: `${info?.vendor ?? ''} ${info?.architecture ?? ''} ${info?.description ?? ''}`.trim() };
}
