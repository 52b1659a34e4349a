// Microphone mode: capture mono PCM with an AudioWorklet-free ScriptProcessor fallback and
// stream it to the server as little-endian f32 chunks after `live_start`.

export async function startMic(send: (pcm: Float32Array) => void): Promise<{ sampleRate: number; stop: () => void }> {
  if (!navigator.mediaDevices?.getUserMedia) throw new Error('this browser gives no microphone access (needs https or localhost)');
  const stream = await navigator.mediaDevices.getUserMedia({ audio: { echoCancellation: false, noiseSuppression: false, autoGainControl: false } });
  const ctx = new AudioContext();
  const src = ctx.createMediaStreamSource(stream);
  const proc = ctx.createScriptProcessor(1024, 1, 1);
  proc.onaudioprocess = (e) => send(new Float32Array(e.inputBuffer.getChannelData(0)));
  src.connect(proc);
  proc.connect(ctx.destination);
  return {
    sampleRate: ctx.sampleRate,
    stop: () => {
      proc.disconnect();
      src.disconnect();
      stream.getTracks().forEach((t) => t.stop());
      void ctx.close();
    },
  };
}
