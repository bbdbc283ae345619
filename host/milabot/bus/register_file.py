"""Slave engine of the bus: a byte-exact model of register_file.cpp (docs/bus.md, "Slave engine").

Used by the host for tests, the shared vectors and simulated modules. The ISR handoff is modelled
too: receive() fills the mailbox, service() executes, respond() answers BUSY while a request waits.
"""

from __future__ import annotations

from collections.abc import Callable

from milabot.bus.frame import (
    MAX_FRAME,
    PROTOCOL_VERSION,
    RESYNC_SEQ,
    Op,
    Request,
    Response,
    decode_request,
    next_seq,
)
from milabot.bus.registers import Access, ModuleKind, RegisterMap, StatusFlag, map_for_kind
from milabot.bus.status import FrameError, Status

# validate_write(reg, data) -> Status, called before anything applies.
ValidateHook = Callable[[int, bytes], Status]
# on_write(reg, length), called after the bytes applied.
WriteHook = Callable[[int, int], None]


class RegisterFile:
    def __init__(
        self,
        address: int,
        kind: ModuleKind,
        register_map: RegisterMap | None = None,
        validate_write: ValidateHook | None = None,
        on_write: WriteHook | None = None,
    ):
        if not 0 <= address <= 0x7F:
            raise ValueError(f"bus address 0x{address:X} is not a 7-bit address")
        self.address = address
        self.kind = ModuleKind(kind)
        self.map = register_map or map_for_kind(self.kind)
        self.validate_write = validate_write
        self.on_write = on_write
        self.regs = bytearray(self.map.space)
        self.begin(0, 0, 0)

    # ---- life cycle -------------------------------------------------------------------------
    def begin(self, uid: int, fw_version: int, now_ms: int) -> None:
        self.regs = bytearray(self.map.space)
        for r in self.map:
            self.regs[r.addr : r.end] = r.type.encode(r.reset)
        self.set("MODULE_KIND", int(self.kind))
        self.set("PROTOCOL_VERSION", PROTOCOL_VERSION)
        self.set("FW_VERSION", fw_version)
        self.set("UID", uid)
        self.set("BUS_ADDRESS", self.address)
        self.set("STATUS", int(StatusFlag.RESET))
        self.last_seq = 0
        self.last_crc = 0
        self.has_last = False
        self.tx = b""
        self.overruns = 0
        self.mailbox: bytes | None = None
        self._error(0, 0, Status.SHORT_FRAME)
        self.last_rx_ms = now_ms
        self._watchdog_latched = False

    # ---- typed access -----------------------------------------------------------------------
    def get(self, name: str) -> int:
        r = self.map[name]
        return r.type.decode(bytes(self.regs[r.addr : r.end]))

    def set(self, name: str, value: int) -> None:
        r = self.map[name]
        self.regs[r.addr : r.end] = r.type.encode(value)

    # ---- ISR side ---------------------------------------------------------------------------
    def receive(self, data: bytes) -> None:
        if len(data) == 0:
            return  # address probe
        if self.mailbox is not None:
            self.overruns = min(self.overruns + 1, 0xFFFF)
            return
        self.mailbox = bytes(data)

    def respond(self) -> bytes:
        if self.mailbox is not None:
            pending = self.mailbox
            reg = pending[2] if len(pending) >= 3 else 0
            return Response(pending[0], Status.BUSY, reg).encode(self.address)
        return self.err if self.send_error else self.tx

    # ---- loop side --------------------------------------------------------------------------
    def service(self, now_ms: int = 0) -> bool:
        if self.mailbox is None:
            return False
        frame, self.mailbox = self.mailbox, None
        self._execute(frame, now_ms)
        return True

    def transact(self, frame: bytes, now_ms: int = 0) -> bytes:
        self.receive(frame)
        self.service(now_ms)
        return self.respond()

    def watchdog_expired(self, now_ms: int) -> bool:
        timeout = self.get("WATCHDOG_TIMEOUT_MS")
        if timeout == 0:
            return False
        expired = ((now_ms - self.last_rx_ms) & 0xFFFFFFFF) > timeout
        if expired and not self._watchdog_latched:
            self.set("STATUS", self.get("STATUS") | StatusFlag.WATCHDOG_EXPIRED)
        self._watchdog_latched = expired
        return expired

    # ---- engine -----------------------------------------------------------------------------
    def _execute(self, frame: bytes, now_ms: int) -> None:
        n = len(frame)
        try:
            req = decode_request(self.address, frame)
        except FrameError as e:
            if e.status == Status.BAD_OP or (e.status == Status.BAD_LENGTH and n <= MAX_FRAME):
                self.last_rx_ms = now_ms
            self._error(e.seq, e.reg, e.status)
            self._count(e.status)
            return
        self.last_rx_ms = now_ms
        crc = int.from_bytes(frame[-2:], "little")
        if self.has_last and req.seq == self.last_seq and crc == self.last_crc:
            self.send_error = False  # retry: replay
            return
        if req.seq != RESYNC_SEQ and req.seq != next_seq(self.last_seq):
            self._error(req.seq, req.reg, Status.BAD_SEQUENCE)
            self._count(Status.BAD_SEQUENCE)
            return
        writes = req.op != Op.READ
        reads = req.op != Op.WRITE
        read_reg, read_len = (req.reg, req.len) if req.op == Op.READ else (req.read_reg, req.read_len)
        st = Status.OK
        if reads:
            st = self.check_block(read_reg, read_len, None)
        if st == Status.OK and writes:
            st = self.check_block(req.reg, req.len, req.payload)
        if st == Status.OK and writes and self.validate_write is not None:
            st = Status(self.validate_write(req.reg, req.payload))
            if st == Status.BUSY:
                self._error(req.seq, req.reg, st)
                return
        self.last_seq, self.last_crc, self.has_last = req.seq, crc, True
        if st != Status.OK:
            self._response(req.seq, st, req.reg, 0)
            self._count(st)
            return
        if writes:
            self._apply(req)
        if reads:
            self._response(req.seq, Status.OK, read_reg, read_len)
        else:
            self._response(req.seq, Status.OK, req.reg, 0)

    def check_block(self, reg: int, length: int, data: bytes | None) -> Status:
        """Status of a block access (data = bytes to write, None for a read)."""
        if reg not in self.map.by_addr:
            inside = self.map.containing(reg)
            return Status.BAD_LENGTH if inside is not None else Status.UNKNOWN_REGISTER
        read_only = out_of_range = False
        offset = 0
        while offset < length:
            r = self.map.by_addr.get(reg + offset)
            if r is None or offset + r.size > length:
                return Status.BAD_LENGTH
            if data is not None:
                if r.access == Access.R:
                    read_only = True
                else:
                    value = r.type.decode(data[offset : offset + r.size])
                    if not r.min <= value <= r.max:
                        out_of_range = True
            offset += r.size
        if read_only:
            return Status.READ_ONLY
        if out_of_range:
            return Status.OUT_OF_RANGE
        return Status.OK

    def _apply(self, req: Request) -> None:
        status_addr = self.map["STATUS"].addr
        old_status = self.regs[status_addr]
        self.regs[req.reg : req.reg + req.len] = req.payload
        if req.reg <= status_addr < req.reg + req.len:
            self.regs[status_addr] = old_status & ~req.payload[status_addr - req.reg] & 0xFF
        if self.on_write is not None:
            self.on_write(req.reg, req.len)
        for r in self.map:
            if r.access == Access.W and req.reg <= r.addr < req.reg + req.len:
                self.regs[r.addr : r.end] = bytes(r.size)

    def _error(self, seq: int, reg: int, status: Status) -> None:
        self.err = Response(seq, status, reg).encode(self.address)
        self.send_error = True

    def _response(self, seq: int, status: Status, reg: int, length: int) -> None:
        payload = bytes(self.regs[reg : reg + length]) if length else b""
        self.tx = Response(seq, status, reg, payload).encode(self.address)
        self.send_error = False

    def _count(self, status: Status) -> None:
        self.set("BUS_ERRORS", min(self.get("BUS_ERRORS") + 1, 0xFFFF))
        self.set("LAST_ERROR", int(status))
