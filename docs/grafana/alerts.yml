# Prometheus alerting rules for pdrig serve (metrics: docs/stream-protocol.md).
# Load with `rule_files: [alerts.yml]` in prometheus.yml; `promtool check rules
# alerts.yml` validates it. Thresholds are for a bench: any loss is worth a look.
groups:
  - name: pdrig-serve
    rules:
      - alert: PdrigSamplesLost
        expr: increase(pdrig_lost_samples_total[5m]) > 0
        for: 0m
        labels:
          severity: warning
        annotations:
          summary: "pdrig: sensor {{ $labels.sensor }} lost samples"
          description: "{{ $value }} frames of sensor {{ $labels.sensor }} never arrived in the last 5 minutes (sequence gaps or UDP overruns); the gaps are marked in the session file."
      - alert: PdrigGapsMarked
        expr: sum by (job, instance, sensor, reason) (increase(pdrig_gaps_total[5m])) > 0
        for: 0m
        labels:
          severity: warning
        annotations:
          summary: "pdrig: gaps ({{ $labels.reason }}) on sensor {{ $labels.sensor }}"
          description: "{{ $value }} gap markers with reason {{ $labels.reason }} in the last 5 minutes."
      - alert: PdrigRecorderFailed
        expr: pdrig_recorder_errors_total > 0
        for: 0m
        labels:
          severity: critical
        annotations:
          summary: "pdrig: the recorder failed"
          description: "The session file stopped growing (disk full or not writable); see /api/status recorder. Frames received since are counted in pdrig_samples_not_recorded_total."
      - alert: PdrigFramesNotRecorded
        expr: increase(pdrig_samples_not_recorded_total[5m]) > 0
        for: 0m
        labels:
          severity: critical
        annotations:
          summary: "pdrig: frames arrive but are not recorded"
          description: "{{ $value }} frames in the last 5 minutes reached the daemon after its recorder failed."
      - alert: PdrigRecorderQueueFilling
        expr: pdrig_queue_depth_bytes > 2 * 1024 * 1024
        for: 1m
        labels:
          severity: warning
        annotations:
          summary: "pdrig: recorder queue of {{ $labels.sensor }} above 2 MiB"
          description: "The recorder falls behind the stream (slow disk?); at the queue limit frames are dropped and marked as gaps."
