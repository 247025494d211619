// Unity: react to motif's segment events over its WebSocket (docs/PROTOCOL.md), with .NET's
// ClientWebSocket (no package needed). Add to a GameObject; start `motif run --config
// config/default.toml` (or `motif demo`) first. Not run by the tests (no Unity on the CI
// machine); the Python subscriber in examples/python/ is.
using System;
using System.Collections.Concurrent;
using System.Net.WebSockets;
using System.Text;
using System.Threading;
using UnityEngine;

public class MotifEvents : MonoBehaviour
{
    public string url = "ws://127.0.0.1:9101/events?types=segment";

    [Serializable]
    public class Segment
    {
        public string @event;
        public string performer;
        public string action;
        public string style;
        public float confidence;
        public int start_frame;
        public int end_frame;
    }

    readonly ConcurrentQueue<string> messages = new ConcurrentQueue<string>();
    ClientWebSocket socket;
    CancellationTokenSource cancel;

    async void Start()
    {
        socket = new ClientWebSocket();
        cancel = new CancellationTokenSource();
        await socket.ConnectAsync(new Uri(url), cancel.Token);
        var buffer = new byte[64 * 1024];
        while (socket.State == WebSocketState.Open && !cancel.IsCancellationRequested)
        {
            var text = new StringBuilder();
            WebSocketReceiveResult result;
            do
            {
                result = await socket.ReceiveAsync(new ArraySegment<byte>(buffer), cancel.Token);
                text.Append(Encoding.UTF8.GetString(buffer, 0, result.Count));
            } while (!result.EndOfMessage);
            messages.Enqueue(text.ToString());
        }
    }

    void Update()
    {
        // Handle events on the main thread, where Unity objects may be touched.
        while (messages.TryDequeue(out var json))
        {
            var segment = JsonUtility.FromJson<Segment>(json);
            if (segment.@event == "segment")
                OnSegment(segment);
        }
    }

    void OnSegment(Segment s)
    {
        // React here: trigger an animation, a sound, a state change...
        Debug.Log($"motif: {s.performer} did {s.action} ({s.style}), frames {s.start_frame}-{s.end_frame}");
    }

    void OnDestroy()
    {
        cancel?.Cancel();
        socket?.Dispose();
    }
}
