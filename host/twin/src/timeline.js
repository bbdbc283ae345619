// Plan playback: play, pause, speed and scrubbing over the plan's duration. The clock is plan
// seconds; `onChange(t)` redraws the world.

export class Timeline {
  constructor(els, onChange) {
    this.els = els;
    this.onChange = onChange;
    this.duration = 0;
    this.t = 0;
    this.playing = false;
    this.speed = Number(els.speed.value) || 1;
    this.last = 0;
    els.play.addEventListener('click', () => (this.playing ? this.pause() : this.play()));
    els.speed.addEventListener('change', () => { this.speed = Number(els.speed.value) || 1; });
    els.scrub.addEventListener('input', () => this.seek((Number(els.scrub.value) / 1000) * this.duration));
  }

  setDuration(d) {
    this.duration = d;
    this.seek(Math.min(this.t, d));
  }

  setSpeed(s) {
    this.speed = s;
    const opt = [...this.els.speed.options].find((o) => Number(o.value) === s);
    if (opt) this.els.speed.value = opt.value;
  }

  play() {
    if (this.t >= this.duration) this.seek(0);
    this.playing = true;
    this.last = performance.now();
    this.els.play.textContent = '⏸';
    this.els.play.setAttribute('aria-label', 'pause');
  }

  pause() {
    this.playing = false;
    this.els.play.textContent = '▶';
    this.els.play.setAttribute('aria-label', 'play');
  }

  seek(t) {
    this.t = Math.max(0, Math.min(t, this.duration));
    this.els.scrub.value = String(this.duration ? Math.round((this.t / this.duration) * 1000) : 0);
    this.els.clock.textContent = `${clock(this.t)} / ${clock(this.duration)}`;
    this.onChange(this.t);
  }

  tick(now) {
    if (!this.playing) return;
    const dt = Math.min(0.25, (now - this.last) / 1000);
    this.last = now;
    this.seek(this.t + dt * this.speed);
    if (this.t >= this.duration) this.pause();
  }

  get ended() { return this.t >= this.duration; }
}

export function clock(s) {
  s = Math.max(0, Math.round(s));
  const h = Math.floor(s / 3600), m = Math.floor((s % 3600) / 60), sec = String(s % 60).padStart(2, '0');
  return h ? `${h}:${String(m).padStart(2, '0')}:${sec}` : `${m}:${sec}`;
}
