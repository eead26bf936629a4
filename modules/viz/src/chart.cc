#include "mmt/viz/chart.h"

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include "grab.h"
#include "mmt/core/error.h"
#include "mmt/core/gl_leak_scope.h"
#include "mmt/viz/display.h"

namespace mmt::viz {

void RenderChart(const ChartSpec& spec, int width, int height, const std::filesystem::path& png) {
  RequireDisplay();
  vtkNew<vtkContextView> view;
  view->GetRenderer()->SetBackground(1, 1, 1);
  view->GetRenderWindow()->SetOffScreenRendering(1);
  view->GetRenderWindow()->SetSize(width, height);
  vtkNew<vtkChartXY> chart;
  view->GetScene()->AddItem(chart);
  chart->SetTitle(spec.title.c_str());
  chart->GetTitleProperties()->SetFontSize(16);
  chart->SetShowLegend(true);
  chart->GetLegend()->SetHorizontalAlignment(vtkChartLegend::RIGHT);
  chart->GetLegend()->SetVerticalAlignment(vtkChartLegend::TOP);
  chart->GetAxis(vtkAxis::BOTTOM)->SetTitle(spec.x_label.c_str());
  chart->GetAxis(vtkAxis::LEFT)->SetTitle(spec.y_label.c_str());
  chart->GetAxis(vtkAxis::BOTTOM)->SetLogScale(spec.log_x);
  chart->GetAxis(vtkAxis::LEFT)->SetLogScale(spec.log_y);
  std::vector<vtkSmartPointer<vtkTable>> tables;
  for (const ChartSeries& s : spec.series) {
    if (s.x.size() != s.y.size() || s.x.empty()) throw Error("chart '" + spec.title + "': series '" + s.name + "' has no points or unequal x and y");
    auto table = vtkSmartPointer<vtkTable>::New();
    vtkNew<vtkDoubleArray> x, y;
    x->SetName((s.name + " x").c_str());
    y->SetName(s.name.c_str());
    table->AddColumn(x);
    table->AddColumn(y);
    table->SetNumberOfRows(static_cast<vtkIdType>(s.x.size()));
    for (size_t i = 0; i < s.x.size(); ++i) {
      table->SetValue(static_cast<vtkIdType>(i), 0, s.x[i]);
      table->SetValue(static_cast<vtkIdType>(i), 1, s.y[i]);
    }
    vtkPlot* plot = chart->AddPlot(s.line ? vtkChart::LINE : vtkChart::POINTS);
    plot->SetInputData(table, 0, 1);
    plot->SetColor(static_cast<unsigned char>(255 * s.color.x()), static_cast<unsigned char>(255 * s.color.y()),
                   static_cast<unsigned char>(255 * s.color.z()), 255);
    plot->SetWidth(2.0);
    if (auto* pts = vtkPlotPoints::SafeDownCast(plot)) {
      const int style[] = {vtkPlotPoints::CIRCLE, vtkPlotPoints::DIAMOND, vtkPlotPoints::CROSS, vtkPlotPoints::SQUARE};
      pts->SetMarkerStyle(style[static_cast<int>(s.marker)]);
      if (!s.line) pts->SetMarkerSize(12);
    }
    tables.push_back(table);
  }
  MMT_GL_ALLOCATIONS_NOT_LEAK_CHECKED();
  view->GetRenderWindow()->Render();
  WritePng(GrabWindow(view->GetRenderWindow()), png);
}

}  // namespace mmt::viz
