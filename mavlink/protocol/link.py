"""Links to a vehicle: connection URLs, the socket link, MAVLink 2 signing.

A *link* sends pymavlink messages and hands back the ones received, one at a time::

    link.send(link.mav.mission_count_encode(1, 1, 3, 0))
    msg = link.recv(timeout=0.25)          # None when nothing arrived in time

Receiving is a poll loop run by whoever waits (the transfer in progress, the mock autopilot's
own thread): no receive thread, so an answer is handled the moment it is read, and nothing
else touches the socket while a transfer holds the link. Two implementations:
:class:`SocketLink` (UDP and outgoing TCP sockets of its own, a listening TCP end and serial
ports through pymavlink's connections; pymavlink encodes, decodes and signs every frame) and
the in-memory pair of :mod:`mavlink.protocol.memory_link` (for deterministic tests).

URLs, pymavlink style or MAVSDK style::

    udpin:127.0.0.1:14550    udp://:14550            udpin://0.0.0.0:14550   listen for UDP
    udpout:127.0.0.1:14550   udpout://127.0.0.1:14550                          send to UDP
    tcp:127.0.0.1:5760       tcp://127.0.0.1:5760    tcpout://127.0.0.1:5760   connect by TCP
    tcpin:127.0.0.1:5760     tcpin://127.0.0.1:5760                            accept TCP
    serial:/dev/ttyUSB0:57600                         serial:///dev/ttyUSB0:57600
"""

from __future__ import annotations

import os

# Must precede the first import of pymavlink.mavutil, which reads it once: without it pymavlink
# writes MAVLink 1 frames, which have no mission_type field (so no fence or rally transfers),
# no signing, and which MAVSDK ignores.
os.environ.setdefault("MAVLINK20", "1")

import contextlib
import hashlib
import re
import select
import socket
import time
from collections import deque
from dataclasses import dataclass
from typing import Any, Literal, Protocol

from pymavlink import mavutil
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from mavlink.errors import InvalidLinkUrl, LinkError
from mavlink.protocol.clock import Clock, SystemClock

# ``mavlink`` above is the MAVLink 2 codec (message classes, ``MAVLink``, every enum), named
# explicitly rather than taken from mavutil: mavutil picks its dialect once, at its first import,
# and code imported before this module may already have made that choice without MAVLINK20.

Message = Any  # a pymavlink MAVLink_message

#: The ground station's address on the link: MAV_COMP_ID_MISSIONPLANNER (190) at system 255,
#: the customary GCS system id.
GCS_SYSTEM, GCS_COMPONENT = 255, 190

#: Seconds between signing timestamps' epoch (2015-01-01 UTC) and the Unix epoch.
_SIGNING_EPOCH = 1420070400

Kind = Literal["udpin", "udpout", "tcp", "tcpin", "serial"]

_SCHEMES: dict[str, Kind] = {
    "udpin:": "udpin",
    "udpin://": "udpin",
    "udp://": "udpin",
    "udpout:": "udpout",
    "udpout://": "udpout",
    "tcp:": "tcp",
    "tcp://": "tcp",
    "tcpout://": "tcp",
    "tcpin:": "tcpin",
    "tcpin://": "tcpin",
    "serial:": "serial",
    "serial://": "serial",
}
_HOST = re.compile(r"^[A-Za-z0-9.\-]+$")


@dataclass(frozen=True, slots=True)
class LinkAddress:
    """A parsed connection URL. ``host``/``port`` for sockets, ``device``/``baud`` for serial."""

    kind: Kind
    host: str = ""
    port: int = 0
    device: str = ""
    baud: int = 0

    @property
    def url(self) -> str:
        """The canonical (pymavlink-style) spelling, e.g. ``udpout:127.0.0.1:14550``."""
        if self.kind == "serial":
            return f"serial:{self.device}:{self.baud}"
        return f"{self.kind}:{self.host}:{self.port}"

    @property
    def listens(self) -> bool:
        """Whether this end waits for its peer to speak first (udpin, tcpin)."""
        return self.kind in ("udpin", "tcpin")


def parse_url(url: str) -> LinkAddress:
    """Parse and validate a connection URL (see the module docstring for the forms).

    >>> parse_url("udp://127.0.0.1:14550").url
    'udpin:127.0.0.1:14550'
    >>> parse_url("udpout:h:70000")
    Traceback (most recent call last):
    ...
    mavlink.errors.InvalidLinkUrl: link URL 'udpout:h:70000': port must be 0..65535, got 70000
    """
    if not isinstance(url, str) or not url.strip():
        raise InvalidLinkUrl(url, f"must be a non-empty string, got {url!r}")
    text = url.strip()
    for prefix in sorted(_SCHEMES, key=len, reverse=True):
        if text.startswith(prefix):
            kind, rest = _SCHEMES[prefix], text[len(prefix) :]
            break
    else:
        known = ", ".join(sorted({p for p in _SCHEMES if p.endswith(":")}))
        raise InvalidLinkUrl(
            url, f"unknown scheme; use one of {known} "
            "(or the MAVSDK forms udp://, udpin://, udpout://, tcp://)"
        )
    if kind == "serial":
        return _parse_serial(url, rest)
    host, sep, port_text = rest.rpartition(":")
    if sep and not host and kind in ("udpin", "tcpin"):
        host = "0.0.0.0"  # MAVSDK's udp://:14540 listens on every interface
    if not sep or not host:
        raise InvalidLinkUrl(url, f"expected {kind}:HOST:PORT")
    if not _HOST.match(host):
        raise InvalidLinkUrl(url, f"host {host!r} is not a hostname or IPv4 address")
    if not port_text.isdigit():
        raise InvalidLinkUrl(url, f"port must be an integer, got {port_text!r}")
    port = int(port_text)
    if port > 65535:
        raise InvalidLinkUrl(url, f"port must be 0..65535, got {port}")
    if port == 0 and kind not in ("udpin", "tcpin"):
        raise InvalidLinkUrl(
            url, "port 0 (any free port) only makes sense "
            "for a listening link (udpin, tcpin)"
        )
    return LinkAddress(kind, host=host, port=port)


def _parse_serial(url: str, rest: str) -> LinkAddress:
    device, sep, baud_text = rest.rpartition(":")
    if not sep or not device:
        raise InvalidLinkUrl(url, "expected serial:DEVICE:BAUD")
    if not baud_text.isdigit() or int(baud_text) == 0:
        raise InvalidLinkUrl(
            url, f"baud rate must be a positive integer, got {baud_text!r}"
        )
    return LinkAddress("serial", device=device, baud=int(baud_text))


def signing_key(secret: bytes | str) -> bytes:
    """The 32-byte MAVLink 2 signing key: raw bytes as given, a passphrase hashed by SHA-256.

    Hashing a passphrase is what MAVProxy's ``signing setup`` does, so both tools derive the
    same key from the same words.
    """
    if isinstance(secret, str):
        if not secret:
            raise ValueError("signing_key: the passphrase must not be empty")
        return hashlib.sha256(secret.encode("utf-8")).digest()
    if isinstance(secret, bytes | bytearray) and len(secret) == 32:
        return bytes(secret)
    size = f" of {len(secret)} bytes" if isinstance(secret, bytes | bytearray) else ""
    raise ValueError(
        f"signing_key must be 32 bytes or a passphrase, got {type(secret).__name__}{size}"
    )


def configure_signing(mav: Any, secret: bytes | str, *, link_id: int = 0) -> None:
    """Sign every outgoing frame and accept only frames signed with the same key.

    The same settings as pymavlink's ``mavfile.setup_signing``, applied to a bare codec so that
    socket and in-memory links share them. The timestamp counts 10 µs ticks since 2015.
    """
    mav.signing.secret_key = signing_key(secret)
    mav.signing.sign_outgoing = True
    mav.signing.allow_unsigned_callback = None
    mav.signing.link_id = link_id
    mav.signing.timestamp = int(max(time.time() - _SIGNING_EPOCH, 0) * 100_000)


def frame_is_signed(msg: Message) -> bool:
    """Whether a received frame carried a signature (valid or not)."""
    header = getattr(msg, "_header", None)
    return bool(header is not None and header.incompat_flags & mavlink.MAVLINK_IFLAG_SIGNED)


class Link(Protocol):
    """What the client and the mock autopilot need from a link."""

    url: str
    clock: Clock  # the time the link's waits are measured in
    mav: Any  # the pymavlink codec: builds messages (``mav.mission_count_encode(...)``)

    def send(self, msg: Message) -> None:
        """Encode ``msg`` (signed, when a key is set) and put it on the link."""
        ...

    def recv(self, timeout: float) -> Message | None:
        """The next message received, waiting up to ``timeout`` seconds; ``None`` if none.

        Frames that fail to parse (bad CRC, missing or wrong signature) are dropped."""
        ...

    def drain(self) -> int:
        """Discard what has arrived and not been read; return how many messages."""
        ...

    @property
    def can_send(self) -> bool:
        """False while a listening end has not heard its peer (nowhere to send to)."""
        ...

    def close(self) -> None: ...


#: Seconds of silence after which a listening UDP end stops answering a peer (while others talk).
_PEER_TIMEOUT = 10.0


class _PolledSocket:
    """A non-blocking socket, waited on with poll: what the UDP and TCP transports share."""

    def __init__(self, sock: socket.socket) -> None:
        self.sock = sock
        self.sock.setblocking(False)
        self._poll = select.poll()
        self._poll.register(self.sock, select.POLLIN)

    @property
    def local_port(self) -> int:
        return self.sock.getsockname()[1]

    def wait(self, timeout: float) -> bool:
        """Whether data is waiting, after at most ``timeout`` seconds."""
        return bool(self._poll.poll(timeout * 1000.0))

    def close(self) -> None:
        self.sock.close()


class _UdpTransport(_PolledSocket):
    """A UDP socket. pymavlink is used for the codec only: its ``mavudp`` bookkeeping per
    message (timestamps, per-system state) cost as much as the rest of an upload.

    A listening end answers every peer it has heard, as pymavlink's does, but forgets one that
    has been silent for :data:`_PEER_TIMEOUT` while others speak: ground stations that come
    and go (one socket per request) would otherwise pile up.
    """

    def __init__(self, address: LinkAddress) -> None:
        self.listens = address.listens
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            if self.listens:
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
                sock.bind((address.host, address.port))
                self.peers: dict[tuple[str, int], float] = {}  # peer -> when last heard
            else:
                self.peers = {(socket.gethostbyname(address.host), address.port): 0.0}
        except OSError:
            sock.close()
            raise
        super().__init__(sock)

    def write(self, buf: bytes) -> None:
        if len(self.peers) > 1:
            self._forget_silent_peers()
        for peer in self.peers:
            with contextlib.suppress(ConnectionRefusedError):  # ICMP: nobody there yet
                self.sock.sendto(buf, peer)

    def _forget_silent_peers(self) -> None:
        latest = max(self.peers.values())
        for peer, heard in list(self.peers.items()):
            if heard < latest - _PEER_TIMEOUT:
                del self.peers[peer]

    def read(self) -> bytes:
        try:
            data, peer = self.sock.recvfrom(65535)
        except (BlockingIOError, ConnectionRefusedError):
            return b""
        if self.listens:
            self.peers[peer] = time.monotonic()
        return data

    def discard(self) -> int:
        """Drop the datagrams waiting, unparsed (one datagram holds whole frames)."""
        count = 0
        while self.read():
            count += 1
        return count

    @property
    def can_send(self) -> bool:
        return bool(self.peers)


class _TcpTransport(_PolledSocket):
    """A TCP connection to a vehicle that listens (``tcp:``), made within a time limit:
    pymavlink's own connect blocks for as long as the system's TCP timeout (minutes)."""

    def __init__(self, address: LinkAddress, connect_timeout: float | None) -> None:
        sock = socket.create_connection((address.host, address.port), connect_timeout)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        super().__init__(sock)

    def write(self, buf: bytes) -> None:
        # A mission message is a few dozen bytes: the socket's buffer takes it whole unless the
        # vehicle stopped reading, and then waiting briefly is all there is to do.
        self.sock.settimeout(_PEER_TIMEOUT)
        try:
            self.sock.sendall(buf)
        finally:
            self.sock.setblocking(False)

    def read(self) -> bytes:
        try:
            data = self.sock.recv(4096)
        except BlockingIOError:
            return b""
        if not data:
            raise ConnectionResetError("the vehicle closed the TCP connection")
        return data

    def discard(self) -> int:
        return 0  # a byte stream is parsed to its frame boundaries by SocketLink.drain

    @property
    def can_send(self) -> bool:
        return True


class _MavfileTransport:
    """A listening TCP end and serial ports through pymavlink's connection objects (bytes in,
    bytes out)."""

    def __init__(self, conn: Any, address: LinkAddress) -> None:
        self.conn = conn
        self.address = address

    @property
    def local_port(self) -> int:
        return self.conn.listen.getsockname()[1]

    def write(self, buf: bytes) -> None:
        self.conn.write(buf)

    def read(self) -> bytes:
        data = self.conn.recv(4096)
        return bytes(data) if data else b""

    def wait(self, timeout: float) -> bool:
        return bool(self.conn.select(timeout))

    def discard(self) -> int:
        return 0  # a byte stream is parsed to its frame boundaries by SocketLink.drain

    @property
    def can_send(self) -> bool:
        return self.address.kind != "tcpin" or self.conn.port is not None

    def close(self) -> None:
        self.conn.close()


class SocketLink:
    """A UDP, TCP or serial link behind the :class:`Link` interface, in real time."""

    def __init__(
        self,
        transport: _UdpTransport | _TcpTransport | _MavfileTransport,
        address: LinkAddress,
        source_system: int,
        source_component: int,
    ) -> None:
        self._transport = transport
        self.address = address
        self.clock: Clock = SystemClock()
        self.mav = mavlink.MAVLink(
            transport, srcSystem=source_system, srcComponent=source_component
        )
        self.mav.robust_parsing = True
        self._pending: deque[Message] = deque()
        self.rejected = 0  # frames refused by the parser: bad CRC, missing or wrong signature
        self.url = (
            f"{address.kind}:{address.host}:{transport.local_port}"
            if address.listens and address.port == 0
            else address.url
        )

    @property
    def can_send(self) -> bool:
        """A listening end has nobody to send to until a peer has spoken."""
        return self._transport.can_send

    def send(self, msg: Message) -> None:
        try:
            self.mav.send(msg)
        except OSError as exc:
            raise LinkError(f"cannot send on {self.url}: {exc}") from exc

    def recv(self, timeout: float) -> Message | None:
        # Wait first, then read: an answer is rarely there the moment we look, and a read
        # that finds nothing costs a system call and an exception.
        deadline = time.monotonic() + max(timeout, 0.0)
        while not self._pending:
            if not self._transport.wait(max(deadline - time.monotonic(), 0.0)):
                return None
            try:
                data = self._transport.read()
            except OSError as exc:
                raise LinkError(f"cannot receive on {self.url}: {exc}") from exc
            if data:
                self._parse(data)
            elif time.monotonic() >= deadline:
                return None
        return self._pending.popleft()

    def _parse(self, data: bytes) -> None:
        # parse_buffer() without its last, empty parse: one datagram is usually one frame
        msg = self.mav.parse_char(data)
        while msg is not None:
            if msg.get_type() == "BAD_DATA":
                self.rejected += 1
            else:
                self._pending.append(msg)
            if not self.mav.buf_len():
                break
            msg = self.mav.parse_char(b"")

    def drain(self) -> int:
        """Discard what has already arrived (late answers to an earlier transfer)."""
        count = len(self._pending) + self._transport.discard()
        self._pending.clear()
        while self.recv(0.0) is not None:
            count += 1
        return count

    def close(self) -> None:
        self._transport.close()


def open_link(
    url: str,
    *,
    source_system: int = GCS_SYSTEM,
    source_component: int = GCS_COMPONENT,
    signing: bytes | str | None = None,
    connect_timeout: float | None = None,
) -> SocketLink:
    """Open a socket or serial link; errors are :class:`InvalidLinkUrl` or :class:`LinkError`.

    ``connect_timeout``: how long a ``tcp:`` link may take to connect (None: the system's).
    """
    address = parse_url(url)
    for name, value in (("source_system", source_system), ("source_component", source_component)):
        if not 1 <= value <= 255:
            raise ValueError(f"{name} must be 1..255, got {value}")
    try:
        if address.kind in ("udpin", "udpout"):
            transport: _UdpTransport | _TcpTransport | _MavfileTransport = _UdpTransport(address)
        elif address.kind == "tcp":
            transport = _TcpTransport(address, connect_timeout)
        else:
            device = address.device if address.kind == "serial" else address.url
            conn = mavutil.mavlink_connection(
                device, baud=address.baud or 115200, retries=0, autoreconnect=False
            )
            transport = _MavfileTransport(conn, address)
    except (OSError, ValueError, ImportError) as exc:
        raise LinkError(f"cannot open {address.url}: {exc}") from exc
    link = SocketLink(transport, address, source_system, source_component)
    if signing is not None:
        configure_signing(link.mav, signing)
    return link
