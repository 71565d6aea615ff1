#include "rt/sim/session_ui.h"

#include <algorithm>
#include <cstdio>

#include "imgui.h"

namespace microsim {
namespace {
const ImVec4 kGreen(0.30f, 0.80f, 0.35f, 1.0f), kAmber(0.95f, 0.70f, 0.15f, 1.0f), kRed(0.95f, 0.25f, 0.20f, 1.0f),
    kGrey(0.60f, 0.60f, 0.62f, 1.0f);

constexpr ImGuiWindowFlags kOverlay = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                                      ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing |
                                      ImGuiWindowFlags_NoNav | ImGuiWindowFlags_NoMove;

void section(const char* title) {
  ImGui::Spacing();
  ImGui::TextColored(ImVec4(0.55f, 0.75f, 0.95f, 1.0f), "%s", title);
  ImGui::Separator();
}

std::string clock(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%02d:%04.1f", int(s) / 60, s - 60.0 * double(int(s) / 60));
  return b;
}
}  // namespace

SessionUi::SessionUi(SessionUiConfig cfg, ControlQueue& controls)
    : cfg_(std::move(cfg)), controls_(controls), visible_(cfg_.labels.size(), true) {}

void SessionUi::update(const std::vector<LiveSnapshot>& snaps, double critical_distance_mm, const SessionHealth& health,
                       const TransferFunction& tf, Projection projection) {
  for (const LiveSnapshot& s : snaps) {
    last_ = s;
    Point p{float(s.time_s), float(s.force_n), float(100.0 * s.metrics.tumour_removed_fraction),
            float(s.metrics.healthy_removed_mm3)};
    if (history_.empty() || p.t - history_.back().t >= 0.1f) history_.push_back(p);  // 10 points a second
    // Over the touched tissue's limit, held: a warning after over_limit_warn_s.
    const TissueProps* t = cfg_.tissues && s.tissue ? &(*cfg_.tissues)[s.tissue] : nullptr;
    const bool over = t && t->force_limit_n > 0.0 && s.force_n > t->force_limit_n;
    if (!over) over_since_s_ = -1.0;
    else if (over_since_s_ < 0.0) over_since_s_ = s.time_s;
  }
  while (!history_.empty() && history_.front().t < float(last_.time_s - cfg_.plot_seconds)) history_.pop_front();
  over_limit_warning_ = over_since_s_ >= 0.0 && last_.time_s - over_since_s_ >= cfg_.over_limit_warn_s;
  critical_mm_ = critical_distance_mm;
  near_warning_ = critical_distance_mm >= 0.0 && critical_distance_mm <= cfg_.warn_distance_mm;
  health_ = health;
  for (size_t i = 0; i < cfg_.labels.size(); ++i) visible_[i] = tf.visible(cfg_.labels[i]);
  projection_ = projection;
}

void SessionUi::drawHud(const WindowRect& a, int eye) {
  if (!hud_ && !help_) return;
  char id[32];
  if (hud_) {
    // Top left, out of the operating field in the middle.
    ImGui::SetNextWindowPos(ImVec2(float(a.at.x) + 8.0f, float(a.at.y) + 8.0f));
    ImGui::SetNextWindowBgAlpha(0.55f);
    std::snprintf(id, sizeof id, "hud%d", eye);
    ImGui::Begin(id, nullptr, kOverlay | ImGuiWindowFlags_NoInputs);
    ImGui::Text("%s", clock(last_.time_s).c_str());
    ImGui::SameLine();
    if (last_.paused) ImGui::TextColored(kAmber, "PAUSED");
    else if (last_.in_fault) ImGui::TextColored(kRed, "DEVICE FAULT");
    else if (last_.safe) ImGui::TextColored(kAmber, "safe");
    // The force gauge: full scale at twice the touched tissue's limit.
    const TissueProps* t = cfg_.tissues && last_.tissue ? &(*cfg_.tissues)[last_.tissue] : nullptr;
    const double limit = t && t->force_limit_n > 0.0 ? t->force_limit_n : 0.0;
    const double scale = limit > 0.0 ? 2.0 * limit : 1.0;
    const ImVec4 colour = limit <= 0.0                   ? kGrey
                          : last_.force_n > limit         ? kRed
                          : last_.force_n > 0.7 * limit   ? kAmber
                                                          : kGreen;
    char label[48];
    std::snprintf(label, sizeof label, "%.2f N", last_.force_n);
    ImGui::PushStyleColor(ImGuiCol_PlotHistogram, colour);
    ImGui::ProgressBar(float(std::min(1.0, last_.force_n / scale)), ImVec2(150.0f, 0.0f), label);
    ImGui::PopStyleColor();
    ImGui::SameLine();
    if (t) ImGui::Text("%s / %.2f N", t->name.c_str(), limit);
    else ImGui::TextColored(kGrey, "no contact");
    if (last_.tool < cfg_.tool_names.size()) {
      ImGui::TextUnformatted(cfg_.tool_names[last_.tool].c_str());
      ImGui::SameLine();
    }
    if (last_.stalled) {
      ImGui::TextColored(kRed, "[STALLED]");
      ImGui::SameLine();
    } else if (last_.drill_rpm > 0.0) {
      ImGui::TextColored(kGreen, "[%.0fk rpm]", last_.drill_rpm * 1e-3);
      ImGui::SameLine();
    }
    ImGui::TextColored(last_.cut_button ? kGreen : kGrey, last_.cut_button ? "[pedal ON ]" : "[pedal off]");
    ImGui::SameLine();
    ImGui::TextColored(last_.clutch ? kAmber : kGrey, last_.clutch ? "[clutch ON ]" : "[clutch off]");
    if (over_limit_warning_) ImGui::TextColored(kRed, "FORCE OVER %s LIMIT", t ? t->name.c_str() : "TISSUE");
    if (near_warning_) ImGui::TextColored(kRed, "VESSEL %.1f mm", critical_mm_);
    if (health_.field && health_.field_metrics.vessels_open > 0)
      ImGui::TextColored(kRed, "VESSEL BLEEDING  %.1f mL lost", health_.field_metrics.blood_loss_ml);
    // The governor drew this view coarser to hold the frame rate: say so.
    if (health_.render_scale < 0.999) ImGui::TextColored(kGrey, "render %.0f %%", 100.0 * health_.render_scale);
    ImGui::End();
  }
  if (help_) {
    ImGui::SetNextWindowPos(ImVec2(float(a.at.x) + 0.5f * float(a.size.x), float(a.at.y) + 0.5f * float(a.size.y)),
                            ImGuiCond_Always, ImVec2(0.5f, 0.5f));
    ImGui::SetNextWindowBgAlpha(0.85f);
    std::snprintf(id, sizeof id, "help%d", eye);
    ImGui::Begin(id, nullptr, kOverlay | ImGuiWindowFlags_NoInputs);
    ImGui::TextUnformatted("microsim keys");
    ImGui::Separator();
    for (const KeyHelp& k : keyHelp()) {
      ImGui::TextColored(kAmber, "%-24s", k.keys);
      ImGui::SameLine();
      ImGui::TextUnformatted(k.what);
    }
    ImGui::End();
  }
}

void SessionUi::drawConsole(const WindowRect& a, void* view, glm::ivec2 view_size) {
  ImGui::SetNextWindowPos(ImVec2(float(a.at.x), float(a.at.y)));
  ImGui::SetNextWindowSize(ImVec2(float(a.size.x), float(a.size.y)));
  ImGui::Begin("supervisor console", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoBringToFrontOnFocus);
  // The wider view on the left, as large as the height allows; the panels beside it.
  const float side = std::max(240.0f, float(a.size.x) * 0.42f);
  const float h = float(a.size.y) - 2.0f * ImGui::GetStyle().WindowPadding.y;
  const float s = std::max(0.1f, std::min((float(a.size.x) - side) / float(view_size.x), h / float(view_size.y)));
  ImGui::Image(view, ImVec2(float(view_size.x) * s, float(view_size.y) * s), ImVec2(0, 1), ImVec2(1, 0));
  ImGui::SameLine();
  ImGui::BeginChild("panels", ImVec2(0, 0), false);
  ImGui::Text("%s  trainee %s  %s", cfg_.scenario.c_str(), cfg_.trainee.c_str(), clock(last_.time_s).c_str());
  if (last_.paused) {
    ImGui::SameLine();
    ImGui::TextColored(kAmber, "PAUSED");
  }
  drawScore();
  drawPlots();
  drawHealth();
  drawControls();
  ImGui::EndChild();
  ImGui::End();
}

void SessionUi::drawScore() {
  const SessionMetrics& m = last_.metrics;
  section("score");
  ImGui::Text("%.1f  (quality %.0f  safety %.0f  efficiency %.0f)", m.composite, m.quality, m.safety, m.efficiency);
  ImGui::Text("tumour removed %.1f %%  (%.0f mm3)", 100.0 * m.tumour_removed_fraction, m.tumour_removed_mm3);
  ImGui::Text("healthy removed %.0f mm3", m.healthy_removed_mm3);
  if (cfg_.tissues) {
    for (uint8_t l : cfg_.labels) {
      const TissueProps& t = (*cfg_.tissues)[l];
      if (l >= kMetricLabels || t.target) continue;
      ImGui::SameLine();
      ImGui::TextColored(t.critical ? kRed : kGrey, " %s %.0f", t.name.c_str(), m.removed_mm3[l]);
    }
  }
  ImGui::Text("force max %.2f N  mean %.2f N  over limit %.1f s", m.max_force_n, m.mean_force_n, m.over_limit_s);
  ImGui::Text("vessel contacts %u (%.1f s)  path %.0f mm", m.critical_contacts, m.critical_contact_s, m.path_length_mm);
  if (last_.resets) ImGui::TextColored(kGrey, "reset %u time(s): removal counts from the last", last_.resets);
  if (health_.field) {
    const FieldMetrics& f = health_.field_metrics;
    section("bleeding");
    ImGui::TextColored(f.vessels_open > 0 ? kRed : kGrey, "blood lost %.2f mL  standing %.2f mL  suctioned %.2f mL",
                       f.blood_loss_ml, f.in_field_ml, f.suctioned_ml);
    ImGui::Text("sources %d open  %d coagulated  %d stopped  control %.1f s mean", f.sources_open, f.coagulated, f.stopped,
                f.mean_control_s);
    ImGui::Text("tumour hidden under blood %.1f s", f.tumour_hidden_s);
  }
}

void SessionUi::drawPlots() {
  section("last 60 s");
  const ImVec2 size(std::max(100.0f, ImGui::GetContentRegionAvail().x), 70.0f);
  plot_.clear();
  float fmax = 0.5f;
  for (const Point& p : history_) {
    plot_.push_back(p.force_n);
    fmax = std::max(fmax, p.force_n);
  }
  char over[48];
  std::snprintf(over, sizeof over, "force %.2f N", double(last_.force_n));
  ImGui::PlotLines("##force", plot_.data(), int(plot_.size()), 0, over, 0.0f, fmax * 1.1f, size);
  plot_.clear();
  float rmax = 1.0f;
  for (const Point& p : history_) {
    plot_.push_back(p.healthy_mm3);
    rmax = std::max(rmax, p.healthy_mm3);
  }
  std::snprintf(over, sizeof over, "healthy removed %.0f mm3", last_.metrics.healthy_removed_mm3);
  ImGui::PlotLines("##healthy", plot_.data(), int(plot_.size()), 0, over, 0.0f, rmax * 1.1f, size);
  plot_.clear();
  for (const Point& p : history_) plot_.push_back(p.tumour_pct);
  std::snprintf(over, sizeof over, "tumour removed %.1f %%", 100.0 * last_.metrics.tumour_removed_fraction);
  ImGui::PlotLines("##tumour", plot_.data(), int(plot_.size()), 0, over, 0.0f, 100.0f, size);
}

void SessionUi::drawHealth() {
  section("haptic loop");
  const bool bad = last_.in_fault || health_.edits_lost > 0;
  ImGui::TextColored(bad ? kRed : kGreen, "%s", last_.in_fault ? "device fault" : "running");
  ImGui::SameLine();
  ImGui::Text(" p99 period error %.0f us  overruns %llu  faults %llu  %.0f fps", health_.period_error_p99_us,
              static_cast<unsigned long long>(last_.overruns), static_cast<unsigned long long>(last_.fault_episodes),
              health_.fps);
  ImGui::Text("ticks %llu  edits %llu  lost %llu", static_cast<unsigned long long>(last_.ticks),
              static_cast<unsigned long long>(last_.edits), static_cast<unsigned long long>(health_.edits_lost));
  if (health_.recording) {
    ImGui::SameLine();
    ImGui::TextColored(health_.recording_dropped ? kAmber : kGreen, " recording (%llu dropped)",
                       static_cast<unsigned long long>(health_.recording_dropped));
  }
}

void SessionUi::drawControls() {
  section("controls");
  if (ImGui::Button(last_.paused ? "Resume" : "Pause")) controls_.push({Command::kTogglePause});
  ImGui::SameLine();
  if (ImGui::Button("Reset scene")) controls_.push({Command::kReset});
  ImGui::SameLine();
  int proj = projection_ == Projection::kParallel ? 1 : 0;
  if (ImGui::RadioButton("perspective", proj == 0) && proj != 0) controls_.push({Command::kToggleProjection});
  ImGui::SameLine();
  if (ImGui::RadioButton("parallel", proj == 1) && proj != 1) controls_.push({Command::kToggleProjection});
  ImGui::TextUnformatted("show:");
  for (size_t i = 0; i < cfg_.labels.size(); ++i) {
    const uint8_t l = cfg_.labels[i];
    bool v = visible_[i];
    const std::string name = cfg_.tissues ? (*cfg_.tissues)[l].name : std::to_string(l);
    ImGui::SameLine();
    if (ImGui::Checkbox((name + "##" + std::to_string(l)).c_str(), &v)) controls_.push({Command::kToggleLabel, l});
  }
  if (ImGui::Button("Show all")) controls_.push({Command::kShowAll});
}

}  // namespace microsim
